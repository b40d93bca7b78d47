# Code generator tests (issue 5): det_tanh and the reference evaluator (runtime only), the
# generator library and command line, generated code against the reference evaluator and the
# trainer's Eigen pass, the cross-compiler bit-exactness matrix, and an installed-package consumer.

evade_add_test(test_policy_runtime
  SOURCES test_det_tanh.cpp test_policy_eval.cpp test_fused_multiply_add.cpp test_int8_kernels.cpp
  LIBS evade::runtime)

# A small rich-layout model with observation normalisation, made by the build: its widths (40, 24)
# leave partial panels, the shipped model (512, 256) has none.
set(EVADE_TEST_RICH_MODEL ${CMAKE_CURRENT_BINARY_DIR}/codegen_test_rich.safetensors)
add_custom_command(
  OUTPUT ${EVADE_TEST_RICH_MODEL}
  COMMAND evade-model random --layout rich --hidden 40,24 --seed 7 --obs-norm --out ${EVADE_TEST_RICH_MODEL}
  DEPENDS evade-model
  COMMENT "evade-model: test model codegen_test_rich.safetensors"
  VERBATIM)
evade_add_policy(TARGET codegen_test_rich MODEL ${EVADE_TEST_RICH_MODEL})
evade_warnings(codegen_test_rich)
# The same model in the fma arithmetic with panels of 16 (partial panels of 8 in both layers).
evade_add_policy(TARGET codegen_test_rich_fma MODEL ${EVADE_TEST_RICH_MODEL} ARITHMETIC fma
                 PANEL_WIDTH 16)
evade_warnings(codegen_test_rich_fma)

# The same model quantized (int8 weights, per-output scales: evade-model quantize), generated in
# fma with panels of 16: int8 tables, partial panels, the fma kernels over dequantized weights.
set(EVADE_TEST_RICH_INT8_MODEL ${CMAKE_CURRENT_BINARY_DIR}/codegen_test_rich_int8.safetensors)
add_custom_command(
  OUTPUT ${EVADE_TEST_RICH_INT8_MODEL}
  COMMAND evade-model quantize ${EVADE_TEST_RICH_MODEL} ${EVADE_TEST_RICH_INT8_MODEL}
  DEPENDS evade-model ${EVADE_TEST_RICH_MODEL}
  COMMENT "evade-model: test model codegen_test_rich_int8.safetensors"
  VERBATIM)
evade_add_policy(TARGET codegen_test_rich_int8 MODEL ${EVADE_TEST_RICH_INT8_MODEL} ARITHMETIC fma
                 PANEL_WIDTH 16)
evade_warnings(codegen_test_rich_int8)

evade_add_test(test_codegen
  SOURCES test_codegen.cpp test_codegen_cli.cpp test_generated_policy.cpp test_codegen_filter.cpp
          test_codegen_fma.cpp test_codegen_int8.cpp
  LIBS evade::codegen evade_shipped_policy evade_shipped_policy_filtered
       evade_shipped_policy_planning codegen_test_rich
       evade_shipped_policy_fma codegen_test_rich_fma evade_shipped_policy_int8
       codegen_test_rich_int8)
target_compile_definitions(test_codegen PRIVATE EVADE_TEST_RICH_MODEL="${EVADE_TEST_RICH_MODEL}"
                                               EVADE_TEST_RICH_INT8_MODEL="${EVADE_TEST_RICH_INT8_MODEL}"
    EVADE_SHIPPED_POLICY_INT8_DIR="$<TARGET_PROPERTY:evade_shipped_policy_int8,EVADE_POLICY_DIR>")
add_dependencies(test_codegen evade-codegen)

if(EVADE_BUILD_TRAIN)
  evade_add_test(test_policy_train
    SOURCES test_policy_vs_eigen.cpp test_policy_controller.cpp
    LIBS evade::train evade_shipped_policy evade_shipped_policy_filtered evade_shipped_policy_fma
         evade_shipped_policy_int8 codegen_test_rich)
  target_compile_definitions(test_policy_train PRIVATE EVADE_TEST_RICH_MODEL="${EVADE_TEST_RICH_MODEL}")
  add_dependencies(test_policy_train evade)
endif()

# Generated code of both models (and the shipped one with the safety filter, projection and planning mode), compiled by g++ / clang++ / aarch64 / 32-bit Arm at every
# optimisation level with default contraction, must reproduce the golden bits.
add_test(NAME codegen_bitexact_matrix
  COMMAND ${CMAKE_SOURCE_DIR}/scripts/bitexact_matrix.sh --work ${CMAKE_CURRENT_BINARY_DIR}/bitexact
          $<TARGET_PROPERTY:evade_shipped_policy,EVADE_POLICY_DIR>:evade_shipped_policy
          $<TARGET_PROPERTY:codegen_test_rich,EVADE_POLICY_DIR>:codegen_test_rich
          $<TARGET_PROPERTY:evade_shipped_policy_filtered,EVADE_POLICY_DIR>:evade_shipped_policy_filtered
          $<TARGET_PROPERTY:evade_shipped_policy_planning,EVADE_POLICY_DIR>:evade_shipped_policy_planning:reduced
          $<TARGET_PROPERTY:codegen_test_rich_fma,EVADE_POLICY_DIR>:codegen_test_rich_fma
          $<TARGET_PROPERTY:evade_shipped_policy_fma,EVADE_POLICY_DIR>:evade_shipped_policy_fma:reduced
          $<TARGET_PROPERTY:codegen_test_rich_int8,EVADE_POLICY_DIR>:codegen_test_rich_int8:reduced)
# A missing cross compiler or qemu shows as SKIPPED (exit 77); with CI=true it fails instead.
set_tests_properties(codegen_bitexact_matrix PROPERTIES TIMEOUT 1800 SKIP_RETURN_CODE 77)

# cmake --install into the build tree, then a separate project finds it and generates a policy.
add_test(NAME codegen_install_consumer
  COMMAND ${CMAKE_COMMAND} -DEVADE_BUILD_DIR=${CMAKE_BINARY_DIR} -DEVADE_SOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -DMODEL=${CMAKE_SOURCE_DIR}/models/policy.safetensors
          -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(codegen_install_consumer PROPERTIES TIMEOUT 600)
