// The safety filter's parameter file reader lives in the code generator's library (evade-codegen
// reads the same files for --safety-filter-params): codegen/include/evade/codegen/
// safety_filter_params.hpp. This header keeps the train side's include path.
#pragma once

#include "evade/codegen/safety_filter_params.hpp"
