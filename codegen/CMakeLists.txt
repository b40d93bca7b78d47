# Code generation: model files in, bit-exact embedded C++ out.
# model_file: reads and writes the policy.safetensors model files (no MuJoCo, Ceres or Eigen).
add_subdirectory(model_file)
# The generator: evade::codegen library, evade-codegen tool, fuzz_codegen (generator.cmake).
include(generator.cmake)
