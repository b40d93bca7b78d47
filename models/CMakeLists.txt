# The shipped policy (models/policy.safetensors), generated and compiled in every build.
# Until training lands it is a seeded random placeholder with the real shapes:
#   evade-model random --layout paper --hidden 512,256 --seed 1 --out models/policy.safetensors
evade_add_policy(TARGET evade_shipped_policy MODEL policy.safetensors)
evade_warnings(evade_shipped_policy)
# In this tree the shipped policy is host code (tests, evade-bench): compile it for the same CPU as
# the host side it is benchmarked against. Bit-exactness does not depend on it (the cross-compiler
# matrix, scripts/bitexact_matrix.sh, checks -march=x86-64 and -march=native alike).
if(EVADE_HOST_NATIVE)
  target_compile_options(evade_shipped_policy PRIVATE -march=native)
endif()

# The same model with the predictive safety filter in controller_step() (models/safety_filter.json,
# which equals the runtime's defaults), so every build compiles and tests the filtered variant.
evade_add_policy(TARGET evade_shipped_policy_filtered MODEL policy.safetensors
                 SAFETY_FILTER SAFETY_FILTER_PARAMS safety_filter.json)
evade_warnings(evade_shipped_policy_filtered)
if(EVADE_HOST_NATIVE)
  target_compile_options(evade_shipped_policy_filtered PRIVATE -march=native)
endif()
# ... and in the filter's planning mode (models/safety_filter_planning.json: planner 1), for its
# golden vectors in the tests and the bit-exactness matrix.
evade_add_policy(TARGET evade_shipped_policy_planning MODEL policy.safetensors
                 SAFETY_FILTER SAFETY_FILTER_PARAMS safety_filter_planning.json)
evade_warnings(evade_shipped_policy_planning)

# The same model in the fma arithmetic (docs/arithmetic.md: each dense-layer multiply-add fused),
# for the tests, the bit-exactness matrix and BM_PolicyGenerated/fma.
# Panel width per target: an fma step's latency (4 cycles) is longer than an add's, so a panel needs
# more independent accumulators than strict's 32 floats to keep the FMA units busy: 128 (8 zmm)
# with AVX-512 (32 vector registers), 64 (8 ymm, of 16) otherwise (the x86-64 build's run-time
# target("fma") kernels are AVX2). Measured: docs/codegen.md, Performance.
set(EVADE_SHIPPED_FMA_PANEL_WIDTH 64)
if(EVADE_HOST_NATIVE)
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_FLAGS -march=native)
  check_cxx_source_compiles("#ifndef __AVX512F__\n#error no AVX-512\n#endif\nint main() {}"
                            EVADE_NATIVE_HAS_AVX512)
  unset(CMAKE_REQUIRED_FLAGS)
  if(EVADE_NATIVE_HAS_AVX512)
    set(EVADE_SHIPPED_FMA_PANEL_WIDTH 128)
  endif()
endif()
evade_add_policy(TARGET evade_shipped_policy_fma MODEL policy.safetensors ARITHMETIC fma
                 PANEL_WIDTH ${EVADE_SHIPPED_FMA_PANEL_WIDTH})
evade_warnings(evade_shipped_policy_fma)
if(EVADE_HOST_NATIVE)
  target_compile_options(evade_shipped_policy_fma PRIVATE -march=native)
endif()

# The shipped model quantized (int8 weights with per-output float scales, docs/arithmetic.md "int8
# weights"; evade-model quantize policy.safetensors policy_int8.safetensors; model card in
# models/README.md), strict, for the tests, the bit-exactness matrix and BM_PolicyGenerated/int8.
evade_add_policy(TARGET evade_shipped_policy_int8 MODEL policy_int8.safetensors)
evade_warnings(evade_shipped_policy_int8)
if(EVADE_HOST_NATIVE)
  target_compile_options(evade_shipped_policy_int8 PRIVATE -march=native)
endif()
