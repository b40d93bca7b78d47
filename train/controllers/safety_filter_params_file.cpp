// Intentionally empty: the reader is codegen/src/safety_filter_params.cpp (one implementation,
// linked by evade_codegen and so by evade_train). Kept so train/CMakeLists.txt needs no change.
#include "controllers/safety_filter_params_file.hpp"
