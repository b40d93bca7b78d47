#!/usr/bin/env bash
# Fuzzes the model file reader (parse_safetensors + policy_from_safetensors) with libFuzzer.
#   scripts/fuzz_model_file.sh [SECONDS]      default 60
# Configures a separate clang build in build-fuzz/ (FUZZ_BUILD_DIR overrides), builds
# fuzz_model_file and evade-model, seeds a corpus with small valid models, and runs for a bounded
# time. Crashing inputs land in build-fuzz/fuzz/artifacts/; the corpus grows across runs.
# Exit status: 0 if no crash was found, libFuzzer's status otherwise.
set -euo pipefail

seconds="${1:-60}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FUZZ_BUILD_DIR:-$root/build-fuzz}"
jobs="${FUZZ_BUILD_JOBS:-2}"

CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DEVADE_BUILD_TRAIN=OFF -DEVADE_BUILD_BENCH=OFF -DEVADE_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j"$jobs" --target fuzz_model_file evade-model

work="$build/fuzz"
corpus="$work/corpus"
mkdir -p "$corpus" "$work/artifacts"

# Seeds: small valid models of every kind the reader accepts (evade files and bare SB3 files,
# one to three hidden layers, with and without observation normalisation).
tool="$build/bin/evade-model"
"$tool" random --layout paper --hidden 4 --seed 1 --out "$corpus/seed_paper_4.safetensors" >/dev/null
"$tool" random --layout paper --hidden 3,2 --seed 2 --obs-norm \
  --out "$corpus/seed_paper_3_2_norm.safetensors" >/dev/null
"$tool" random --layout rich --hidden 2,2,2 --seed 3 --obs-norm \
  --out "$corpus/seed_rich_2_2_2_norm.safetensors" >/dev/null
"$tool" random --layout paper --hidden 2 --seed 4 --bare --out "$corpus/seed_bare.safetensors" >/dev/null
"$tool" random --layout paper --hidden 2 --seed 5 --obs-norm --bare \
  --out "$corpus/seed_bare_norm.safetensors" >/dev/null

# Tokens of the format, so mutations reach past the JSON parser more often.
dict="$work/model_file.dict"
cat >"$dict" <<'TOKENS'
"{"
"}"
"__metadata__"
"dtype"
"shape"
"data_offsets"
"F32"
"F64"
"F16"
"BF16"
"I64"
"latent_pi.0.weight"
"latent_pi.0.bias"
"latent_pi.2.weight"
"latent_pi.2.bias"
"latent_pi.4.weight"
"mu.weight"
"mu.bias"
"log_std.weight"
"log_std.bias"
"obs_rms.mean"
"obs_rms.var"
"evade-policy"
"format_version"
"obs_layout"
"paper"
"rich"
"content_hash"
"sha256:"
"training_config"
TOKENS

"$build/bin/fuzz_model_file" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -max_len=16384 -dict="$dict" -artifact_prefix="$work/artifacts/" -print_final_stats=1 "$corpus"
