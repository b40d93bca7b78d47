#!/usr/bin/env bash
# Fuzzes the RTDE package stream + parsers and the perception packet parser with libFuzzer.
#   scripts/fuzz_rtde.sh [SECONDS]      default 60, per target
# Clang build in build-fuzz-rtde/ (FUZZ_BUILD_DIR overrides), ASan + UBSan; the corpora start
# from the committed ones (tests/fuzz_corpus/rtde_package, perception_packet) and grow in
# BUILD_DIR/fuzz/TARGET/; crashing inputs land in BUILD_DIR/fuzz/artifacts/. Exit status 0 if
# neither target found a crash.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FUZZ_BUILD_DIR:-$root/build-fuzz-rtde}"
seconds="${1:-60}"
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DEVADE_BUILD_TRAIN=OFF -DEVADE_BUILD_BENCH=OFF -DEVADE_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j"${FUZZ_BUILD_JOBS:-2}" --target fuzz_rtde_package fuzz_perception_packet
status=0
for target in rtde_package perception_packet; do
  corpus="$build/fuzz/$target"
  mkdir -p "$corpus" "$build/fuzz/artifacts"
  cp "$root"/tests/fuzz_corpus/$target/* "$corpus"/
  "$build/bin/fuzz_$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=9000 -artifact_prefix="$build/fuzz/artifacts/" -print_final_stats=1 "$corpus" ||
    status=$?
done
exit $status
