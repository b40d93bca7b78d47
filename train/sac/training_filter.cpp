// Runs the canonical arithmetic of the filter, so strict FP for the whole file (as
// controllers/filter_controller.cpp).
#include "evade/runtime/strict_fp.hpp"
EVADE_STRICT_FP_FILE

#include "sac/training_filter.hpp"

#include <stdexcept>

#include "evade/codegen/safety_filter_params.hpp"
#include "evade/runtime/benchmark_spec.hpp"

namespace evade::sac {

TrainingFilter::TrainingFilter(const std::string& params_file, int num_envs) {
  try {
    config_ = load_safety_filter_param_file(params_file);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("config 'safety_filter': " + std::string(e.what()));
  }
  states_.resize(static_cast<size_t>(num_envs));
  for (SafetyFilterState& s : states_) safety_filter_reset(&s, config_);
}

void TrainingFilter::apply(const VecEnv& venv, const Mat<float>& actions, Mat<float>* executed) {
  const float scale = static_cast<float>(spec::kActionScale);
  *executed = actions;
  for (int i = 0; i < venv.size(); ++i) {
    float nominal[ur5e::kNumJoints];
    for (int j = 0; j < ur5e::kNumJoints; ++j) nominal[j] = actions(j, i) * scale;
    SafetyFilterInputs in;
    in.raw = venv.env(i).inputs();
    in.qdot_nominal = nominal;
    const SafetyFilterOutput out =
        safety_filter_step(config_, &states_[static_cast<size_t>(i)], in);
    for (int j = 0; j < ur5e::kNumJoints; ++j) (*executed)(j, i) = out.qdot[j] / scale;
    ++cycles_;
    if (out.acted) ++acted_;
  }
}

double TrainingFilter::change(const Mat<float>& actions, const Mat<float>& executed, int i) {
  double sum = 0.0;
  for (int j = 0; j < ur5e::kNumJoints; ++j) {
    const double d = static_cast<double>(executed(j, i)) - static_cast<double>(actions(j, i));
    sum += d * d;
  }
  return sum / ur5e::kNumJoints;
}

void TrainingFilter::reset(int i) {
  safety_filter_reset(&states_[static_cast<size_t>(i)], config_);
}

void TrainingFilter::save(BinaryWriter* w) const {
  w->put_vector(states_);
  w->put(cycles_);
  w->put(acted_);
}

void TrainingFilter::load(BinaryReader* r) {
  const std::vector<SafetyFilterState> states = r->get_vector<SafetyFilterState>();
  if (states.size() != states_.size())
    throw std::runtime_error("checkpoint: " + std::to_string(states.size()) +
                             " safety filter states for " + std::to_string(states_.size()) +
                             " environments");
  states_ = states;
  cycles_ = r->get<long long>();
  acted_ = r->get<long long>();
}

}  // namespace evade::sac
