// Observation layouts: names and sizes. The builder (observation.hpp) computes them; model files
// name their layout, and the code generator and trainer check sizes against this table.
#pragma once

#include <cstring>

#include "evade/runtime/ur5e.hpp"

namespace evade {

enum class ObsLayout { kPaper = 0, kRich = 1, kRichStamped = 2 };

struct ObsLayoutInfo {
  ObsLayout layout;
  const char* name;
  int dim;
};

// paper (20): q[6], target - ee[3], reference-point distances to the obstacle surface[10],
// radius[1]. rich (32): paper + obstacle centre - ee[3] + obstacle velocity estimate[3] + previous
// action[6]. rich_stamped (32): rich's entries and meaning, from the measurement stamps
// (RawInputs::obstacle_age / obstacle_new): the velocity is fitted over the measurements' capture
// times and the centre is extrapolated to now (latency compensation). Under ideal perception it
// reads as rich, so a rich model runs on it unchanged (latency_compensated()).
constexpr int kPaperObsDim = ur5e::kNumJoints + 3 + ur5e::kNumReferencePoints + 1;
constexpr int kRichObsDim = kPaperObsDim + 3 + 3 + ur5e::kNumJoints;
constexpr int kMaxObsDim = kRichObsDim;
constexpr int kActionDim = ur5e::kNumJoints;

constexpr ObsLayoutInfo kObsLayouts[] = {
    {ObsLayout::kPaper, "paper", kPaperObsDim},
    {ObsLayout::kRich, "rich", kRichObsDim},
    {ObsLayout::kRichStamped, "rich_stamped", kRichObsDim},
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

// The layout that gives `layout`'s entries with latency compensation: rich -> rich_stamped (same
// size and meaning); the others have no compensated form and are returned unchanged.
inline ObsLayout latency_compensated(ObsLayout layout) {
  return layout == ObsLayout::kRich ? ObsLayout::kRichStamped : layout;
}

}  // namespace evade
