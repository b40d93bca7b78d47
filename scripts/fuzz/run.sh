#!/usr/bin/env bash
# Shared driver of the libFuzzer scripts (scripts/fuzz_codegen.sh, scripts/fuzz_model_file.sh).
#   scripts/fuzz/run.sh TARGET BUILD_DIR DICT [SECONDS]
# Configures a clang build in BUILD_DIR (FUZZ_BUILD_DIR overrides), builds TARGET and evade-model,
# seeds a corpus with small valid models and the committed corpora, and runs TARGET for SECONDS
# (default 60). Crashing inputs land in BUILD_DIR/fuzz/artifacts/; the corpus grows across runs.
# Exit status: 0 if no crash was found, libFuzzer's status otherwise.
set -euo pipefail

target="$1"
build="${FUZZ_BUILD_DIR:-$2}"
dict="$3"
seconds="${4:-60}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
jobs="${FUZZ_BUILD_JOBS:-2}"

CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DEVADE_BUILD_TRAIN=OFF -DEVADE_BUILD_BENCH=OFF -DEVADE_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j"$jobs" --target "$target" evade-model

work="$build/fuzz"
corpus="$work/corpus"
mkdir -p "$corpus" "$work/artifacts"

# Seeds: small valid models of every kind the reader and the generator accept (both layouts, one
# to three hidden layers, partial 32-wide panels, with and without normalisation, evade files and
# bare SB3 files).
tool="$build/bin/evade-model"
seed() {
  local name="$1"
  shift
  "$tool" random "$@" --out "$corpus/seed_$name.safetensors" >/dev/null
}
seed paper_4 --layout paper --hidden 4 --seed 1
seed paper_3_2_norm --layout paper --hidden 3,2 --seed 2 --obs-norm
seed rich_2_2_2_norm --layout rich --hidden 2,2,2 --seed 3 --obs-norm
seed paper_33 --layout paper --hidden 33 --seed 4
seed bare --layout paper --hidden 2 --seed 5 --bare
seed bare_norm --layout paper --hidden 2 --seed 6 --obs-norm --bare
seed bare_3_2_norm --layout paper --hidden 3,2 --seed 7 --obs-norm --bare
seed bare_33 --layout paper --hidden 33 --seed 8 --bare
# And the committed corpora (tests/fuzz_corpus/, replayed by CTest): one input per refusal.
cp "$root"/tests/fuzz_corpus/*/*.safetensors "$corpus"/

"$build/bin/$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
  -max_len=16384 -dict="$dict" -artifact_prefix="$work/artifacts/" -print_final_stats=1 "$corpus"
