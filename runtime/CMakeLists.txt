# evade::runtime: header-only, standard headers only, no heap, no exceptions.
# It is what generated inference code and firmware compile against.
add_library(evade_runtime INTERFACE)
add_library(evade::runtime ALIAS evade_runtime)
target_include_directories(evade_runtime INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(evade_runtime INTERFACE cxx_std_17)
# Bit-exact arithmetic: no fused multiply-add contraction in code that uses the runtime
# (see strict_fp.hpp and docs/arithmetic.md).
target_compile_options(evade_runtime INTERFACE $<$<OR:$<CXX_COMPILER_ID:GNU>,$<CXX_COMPILER_ID:Clang>>:-ffp-contract=off>)
