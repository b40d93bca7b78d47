#!/usr/bin/env bash
# Quick-start command 2: set-up, build, and run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
# --no-tests=error: a build that registered no tests fails instead of passing empty.
ctest --test-dir "${BUILD_DIR:-build}" -j "${JOBS:-2}" --output-on-failure --timeout 900 --no-tests=error
