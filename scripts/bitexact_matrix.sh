#!/usr/bin/env bash
# The bit-exactness matrix: compiles generated policy code plus its golden check
# (tests/bitexact/golden_main.cpp) with every compiler, optimisation level and target below, each
# with its DEFAULT floating-point contraction setting, runs it, and requires output bits identical
# to the golden vectors (computed by the reference evaluator at generation time).
#   scripts/bitexact_matrix.sh [--work DIR] GENERATED_DIR:NAME[:reduced] [...]
#     (:reduced: only -O2 of each compiler and target below, plus the fma checks and controls;
#     for a large model whose kernels a small model already runs through the whole matrix)
#     g++, clang++          x {-O0, -O2, -O3, -Os} x {-march=x86-64, -march=native}
#     aarch64-linux-gnu-g++ x {-O0, -O2, -O3, -Os}, run under qemu-aarch64
#     arm-linux-gnueabihf-g++ x {-O0, -O2, -O3, -Os} (+ -O3 for Cortex-A7 with FMA), qemu-arm
# A policy generated with --arithmetic fma (its header says kFma) also runs its software fused
# multiply-add (-DEVADE_FMA_SOFTWARE) with g++, clang++ and aarch64, and its -march=x86-64 build
# (which picks the target("fma") kernels at run time) under qemu-x86_64 -cpu Nehalem, a CPU
# without FMA, where it must fall back to the software path; 32-bit Arm without VFPv4 is software
# anyway, the Cortex-A7 build the vfma instruction.
# Controls (shows the check can fail): the same code with the strict-FP pragmas compiled out,
# on targets where the compiler contracts by default, must NOT match; for an fma policy, also the
# runtime with its fused multiply-add replaced by a rounded product and sum.
# A cross target whose compiler or qemu is missing is skipped and listed as SKIPPED. Exit status:
# 1 if a configuration failed (or a control matched); else 77 (CTest's SKIP_RETURN_CODE) if a
# target group was skipped, or 1 instead with CI=true (.ci/run: set-up installs every target);
# else 0.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
work="${TMPDIR:-/tmp}/evade-bitexact.$$"
if [[ "${1:-}" == "--work" ]]; then
  work="$2"
  shift 2
fi
if (($# == 0)); then
  echo "usage: $0 [--work DIR] GENERATED_DIR:NAME ..." >&2
  exit 2
fi
mkdir -p "$work"

runtime_include="$root/runtime/include"
main_cpp="$root/tests/bitexact/golden_main.cpp"
warnings=(-Wall -Wextra -Wpedantic -Werror)
ran=0
failed=0
skipped=()

# The runtime with every EVADE_STRICT_FP_* macro empty, for the controls.
control_include="$work/control-include"
rm -rf "$control_include"
cp -r "$runtime_include" "$control_include"
sed -i -e '/^#if defined(__clang__)$/,/^#endif$/d' "$control_include/evade/runtime/strict_fp.hpp"
cat >>"$control_include/evade/runtime/strict_fp.hpp" <<'EOF'
// CONTROL BUILD: strict floating point switched off.
#define EVADE_STRICT_FP_BEGIN
#define EVADE_STRICT_FP_END
#define EVADE_STRICT_FP_FILE
EOF

# The runtime with the fma arithmetic's multiply-add unfused (a * b + c, strict), for the controls.
unfused_include="$work/unfused-include"
rm -rf "$unfused_include"
cp -r "$runtime_include" "$unfused_include"
sed -i -e 's/return __builtin_fmaf(a, b, c);/return a * b + c;/' \
  -e 's/return policy_fmaf_software(a, b, c);/return a * b + c;/' \
  "$unfused_include/evade/runtime/fused_multiply_add.hpp"
sed -i -e 's/return __builtin_fmaf(w, x, acc);/return acc + w * x;/' \
  -e 's/return policy_fmaf(w, x, acc);/return acc + w * x;/' \
  -e 's/return policy_fmaf_software(w, x, acc);/return acc + w * x;/' \
  "$unfused_include/evade/runtime/policy_kernels.hpp"
if ! grep -q 'return acc + w \* x;' "$unfused_include/evade/runtime/policy_kernels.hpp" ||
    grep -q '__builtin_fmaf(' "$unfused_include/evade/runtime/policy_kernels.hpp" \
      "$unfused_include/evade/runtime/fused_multiply_add.hpp"; then
  echo "bitexact_matrix: could not unfuse the runtime's multiply-add for the fma control" >&2
  exit 1
fi

# build_and_run LABEL EXPECT(match|differ) DIR NAME INCLUDE RUNNER COMPILER FLAGS...
build_and_run() {
  local label="$1" expect="$2" dir="$3" name="$4" include="$5" runner="$6" compiler="$7"
  shift 7
  local exe="$work/$name-$(echo "$label" | tr -c 'A-Za-z0-9' '_')"
  local log="$exe.log"
  if ! "$compiler" -std=c++17 "$@" "${warnings[@]}" -I"$dir" -I"$include" \
      -DEVADE_POLICY_NS="$name" "-DEVADE_POLICY_GOLDEN=\"${name}_golden.hpp\"" \
      "$main_cpp" "$dir/$name.cpp" -o "$exe" >"$log" 2>&1; then
    printf '%-66s BUILD FAILED\n' "$name $label"
    sed 's/^/    /' "$log" | head -20
    failed=$((failed + 1))
    return
  fi
  local output status=0
  output="$($runner "$exe" 2>&1)" || status=$?
  ran=$((ran + 1))
  local verdict
  if [[ "$expect" == match ]]; then
    if ((status == 0)); then verdict="ok"; else verdict="MISMATCH"; failed=$((failed + 1)); fi
  else
    if ((status != 0)) && [[ "$output" == *"mismatches"* ]]; then
      verdict="ok (control differs, as it must)"
    else
      verdict="CONTROL MATCHED: the check did not detect contraction"
      failed=$((failed + 1))
    fi
  fi
  printf '%-66s %s  %s\n' "$name $label" "$output" "$verdict"
}

have() { command -v "$1" >/dev/null 2>&1; }

for spec in "$@"; do
  opts=(-O0 -O2 -O3 -Os)
  if [[ "$spec" == *:reduced ]]; then
    spec="${spec%:reduced}"
    opts=(-O2)
  fi
  dir="${spec%:*}"
  name="${spec##*:}"
  if [[ ! -f "$dir/$name.cpp" || ! -f "$dir/${name}_golden.hpp" ]]; then
    echo "bitexact_matrix: $dir/$name.cpp or ${name}_golden.hpp missing" >&2
    exit 2
  fi
  fma=0
  if grep -q 'kArithmetic = evade::PolicyArithmetic::kFma;' "$dir/$name.hpp"; then fma=1; fi
  echo "== $name ($dir)$( ((fma)) && echo ', arithmetic fma')"
  for compiler in g++ clang++; do
    for march in x86-64 native; do
      for opt in "${opts[@]}"; do
        build_and_run "$compiler $opt -march=$march" match "$dir" "$name" "$runtime_include" "" \
          "$compiler" "$opt" "-march=$march"
      done
    done
  done
  if have aarch64-linux-gnu-g++ && have qemu-aarch64; then
    for opt in "${opts[@]}"; do
      build_and_run "aarch64-linux-gnu-g++ $opt (qemu)" match "$dir" "$name" "$runtime_include" \
        "qemu-aarch64 -L /usr/aarch64-linux-gnu" aarch64-linux-gnu-g++ "$opt"
    done
  else
    skipped+=("aarch64 for $name (aarch64-linux-gnu-g++ or qemu-aarch64 missing: apt-get install g++-aarch64-linux-gnu qemu-user)")
  fi
  if have arm-linux-gnueabihf-g++ && have qemu-arm; then
    for opt in "${opts[@]}"; do
      build_and_run "arm-linux-gnueabihf-g++ $opt (qemu)" match "$dir" "$name" "$runtime_include" \
        "qemu-arm -L /usr/arm-linux-gnueabihf" arm-linux-gnueabihf-g++ "$opt"
    done
    build_and_run "arm-linux-gnueabihf-g++ -O3 cortex-a7 vfpv4/FMA (qemu)" match "$dir" "$name" \
      "$runtime_include" "qemu-arm -L /usr/arm-linux-gnueabihf" arm-linux-gnueabihf-g++ -O3 \
      -mcpu=cortex-a7 -mfpu=neon-vfpv4
  else
    skipped+=("32-bit Arm for $name (arm-linux-gnueabihf-g++ or qemu-arm missing: apt-get install g++-arm-linux-gnueabihf qemu-user)")
  fi

  if ((fma)); then
    for compiler in g++ clang++; do
      build_and_run "$compiler -O2 -march=x86-64 software fma" match "$dir" "$name" \
        "$runtime_include" "" "$compiler" -O2 -march=x86-64 -DEVADE_FMA_SOFTWARE
    done
    if have qemu-x86_64; then
      build_and_run "g++ -O3 -march=x86-64 (qemu-x86_64 -cpu Nehalem: no FMA)" match "$dir" \
        "$name" "$runtime_include" "qemu-x86_64 -cpu Nehalem" g++ -O3 -march=x86-64
    else
      skipped+=("x86-64 without FMA for $name (qemu-x86_64 missing: apt-get install qemu-user)")
    fi
    if have aarch64-linux-gnu-g++ && have qemu-aarch64; then
      build_and_run "aarch64-linux-gnu-g++ -O2 software fma (qemu)" match "$dir" "$name" \
        "$runtime_include" "qemu-aarch64 -L /usr/aarch64-linux-gnu" aarch64-linux-gnu-g++ -O2 \
        -DEVADE_FMA_SOFTWARE
    fi
    build_and_run "CONTROL g++ -O3 -march=native, fma unfused" differ "$dir" "$name" \
      "$unfused_include" "" g++ -O3 -march=native
    build_and_run "CONTROL g++ -O2 -march=x86-64 software fma, fma unfused" differ "$dir" \
      "$name" "$unfused_include" "" g++ -O2 -march=x86-64 -DEVADE_FMA_SOFTWARE
  fi

  # Controls: without the pragmas, compilers that contract by default must change the bits.
  if grep -qw fma /proc/cpuinfo; then
    build_and_run "CONTROL g++ -O3 -march=native, no strict FP" differ "$dir" "$name" \
      "$control_include" "" g++ -O3 -march=native
    build_and_run "CONTROL clang++ -O3 -march=native, no strict FP" differ "$dir" "$name" \
      "$control_include" "" clang++ -O3 -march=native
  fi
  if have aarch64-linux-gnu-g++ && have qemu-aarch64; then
    build_and_run "CONTROL aarch64-linux-gnu-g++ -O2, no strict FP" differ "$dir" "$name" \
      "$control_include" "qemu-aarch64 -L /usr/aarch64-linux-gnu" aarch64-linux-gnu-g++ -O2
  fi
done

for s in "${skipped[@]+"${skipped[@]}"}"; do echo "SKIPPED: $s"; done
echo "bitexact_matrix: $ran configurations ran, $failed failed, ${#skipped[@]} target groups skipped"
((ran > 0 && failed == 0)) || exit 1
if ((${#skipped[@]} > 0)); then
  if [[ "${CI:-}" == true ]]; then
    echo "bitexact_matrix: CI=true and target groups were skipped (scripts/setup.sh installs them)"
    exit 1
  fi
  exit 77
fi
