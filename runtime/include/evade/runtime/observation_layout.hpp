// Observation layouts: names and sizes. The builder (observation.hpp) computes them; model files
// name their layout, and the code generator and trainer check sizes against this table.
#pragma once

#include <cstring>

#include "evade/runtime/ur5e.hpp"

namespace evade {

enum class ObsLayout { kPaper = 0, kRich = 1 };

struct ObsLayoutInfo {
  ObsLayout layout;
  const char* name;
  int dim;
};

// paper (20): q[6], target - ee[3], reference-point distances to the obstacle surface[10],
// radius[1]. rich (32): paper + obstacle centre - ee[3] + obstacle velocity estimate[3] + previous
// action[6].
constexpr int kPaperObsDim = ur5e::kNumJoints + 3 + ur5e::kNumReferencePoints + 1;
constexpr int kRichObsDim = kPaperObsDim + 3 + 3 + ur5e::kNumJoints;
constexpr int kMaxObsDim = kRichObsDim;
constexpr int kActionDim = ur5e::kNumJoints;

constexpr ObsLayoutInfo kObsLayouts[] = {
    {ObsLayout::kPaper, "paper", kPaperObsDim},
    {ObsLayout::kRich, "rich", kRichObsDim},
};

// Looks a layout up by name; false if unknown.
inline bool find_obs_layout(const char* name, ObsLayoutInfo* out) {
  for (const ObsLayoutInfo& info : kObsLayouts) {
    if (std::strcmp(info.name, name) == 0) {
      *out = info;
      return true;
    }
  }
  return false;
}

inline const ObsLayoutInfo& obs_layout_info(ObsLayout layout) {
  return kObsLayouts[static_cast<int>(layout)];
}

}  // namespace evade
