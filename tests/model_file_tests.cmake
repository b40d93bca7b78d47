evade_add_test(test_model_file
  SOURCES test_safetensors.cpp test_policy_model.cpp test_policy_quantized.cpp
  LIBS evade::model_file)
# The evade-model command line tests run the tool from build/bin.
add_dependencies(test_model_file evade-model)
