#!/usr/bin/env bash
# Fuzzes the generator path (parse_safetensors + policy_from_safetensors + generate_sources) with
# libFuzzer.
#   scripts/fuzz_codegen.sh [SECONDS]      default 60
# Clang build in build-fuzz-codegen/ (FUZZ_BUILD_DIR overrides); crashing inputs land in
# build-fuzz-codegen/fuzz/artifacts/. Details: scripts/fuzz/run.sh.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
exec "$here/fuzz/run.sh" fuzz_codegen "$root/build-fuzz-codegen" "$here/fuzz/codegen.dict" "$@"
