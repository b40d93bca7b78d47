#!/usr/bin/env bash
# Fuzzes the generator path (parse_safetensors + policy_from_safetensors + generate_sources) with
# libFuzzer.
#   scripts/fuzz_codegen.sh [SECONDS]      default 60
# Configures a separate clang build in build-fuzz-codegen/ (FUZZ_BUILD_DIR overrides), builds
# fuzz_codegen and evade-model, seeds a corpus with small valid models, and runs for a bounded
# time. Crashing inputs land in build-fuzz-codegen/fuzz/artifacts/; the corpus grows across runs.
# Exit status: 0 if no crash was found, libFuzzer's status otherwise.
set -euo pipefail

seconds="${1:-60}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FUZZ_BUILD_DIR:-$root/build-fuzz-codegen}"
jobs="${FUZZ_BUILD_JOBS:-2}"

CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DEVADE_BUILD_TRAIN=OFF -DEVADE_BUILD_BENCH=OFF -DEVADE_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j"$jobs" --target fuzz_codegen evade-model

work="$build/fuzz"
corpus="$work/corpus"
mkdir -p "$corpus" "$work/artifacts"

# Seeds: small valid models of every kind the generator accepts (both layouts, one to three
# hidden layers, partial panels, with and without normalisation, evade and bare SB3 files).
tool="$build/bin/evade-model"
"$tool" random --layout paper --hidden 4 --seed 1 --out "$corpus/seed_paper_4.safetensors" >/dev/null
"$tool" random --layout paper --hidden 3,2 --seed 2 --obs-norm \
  --out "$corpus/seed_paper_3_2_norm.safetensors" >/dev/null
"$tool" random --layout rich --hidden 2,2,2 --seed 3 --obs-norm \
  --out "$corpus/seed_rich_2_2_2_norm.safetensors" >/dev/null
"$tool" random --layout paper --hidden 33 --seed 4 --out "$corpus/seed_paper_33.safetensors" >/dev/null
"$tool" random --layout paper --hidden 2 --seed 5 --bare --out "$corpus/seed_bare.safetensors" >/dev/null
"$tool" random --layout paper --hidden 3,2 --seed 6 --obs-norm --bare \
  --out "$corpus/seed_bare_3_2_norm.safetensors" >/dev/null
"$tool" random --layout paper --hidden 33 --seed 7 --bare --out "$corpus/seed_bare_33.safetensors" >/dev/null

dict="$work/codegen.dict"
cat >"$dict" <<'TOKENS'
"__metadata__"
"dtype"
"shape"
"data_offsets"
"F32"
"F64"
"F16"
"BF16"
"latent_pi.0.weight"
"latent_pi.0.bias"
"latent_pi.2.weight"
"latent_pi.2.bias"
"latent_pi.4.weight"
"latent_pi.4.bias"
"mu.weight"
"mu.bias"
"log_std.weight"
"log_std.bias"
"obs_rms.mean"
"obs_rms.var"
"evade-policy"
"format_version"
"obs_layout"
"obs_norm_eps"
"obs_clip"
"git_commit"
"paper"
"rich"
"content_hash"
TOKENS

"$build/bin/fuzz_codegen" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -max_len=16384 -dict="$dict" -artifact_prefix="$work/artifacts/" -print_final_stats=1 "$corpus"
