#!/usr/bin/env bash
# Fuzzes the model file reader (parse_safetensors + policy_from_safetensors) with libFuzzer.
#   scripts/fuzz_model_file.sh [SECONDS]      default 60
# Clang build in build-fuzz/ (FUZZ_BUILD_DIR overrides); crashing inputs land in
# build-fuzz/fuzz/artifacts/. Details: scripts/fuzz/run.sh.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
exec "$here/fuzz/run.sh" fuzz_model_file "$root/build-fuzz" "$here/fuzz/model_file.dict" "$@"
