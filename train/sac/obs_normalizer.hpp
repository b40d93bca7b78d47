// ObsNormalizer: running mean and variance of observations (SB3 VecNormalize's RunningMeanStd,
// float64, count starting at 1e-4), normalising as clip((o - mean) / sqrt(var + eps), +-clip).
// It learns from every observation the environments produce during training and is frozen into
// the model file at export. Normalisation is applied when a batch is sampled, as SB3 does.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/binary_io.hpp"

namespace evade::sac {

class ObsNormalizer {
 public:
  ObsNormalizer() = default;
  ObsNormalizer(int dim, double eps, double clip)
      : mean_(dim, 0.0), var_(dim, 1.0), eps_(eps), clip_(clip) {}

  // Folds in `n` observations (row-major [n][dim]) with the parallel-variance update.
  void update(const float* obs, int n) {
    const int dim = static_cast<int>(mean_.size());
    std::vector<double> bm(dim, 0.0), bv(dim, 0.0);
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < dim; ++i) bm[i] += obs[k * dim + i];
    for (int i = 0; i < dim; ++i) bm[i] /= n;
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < dim; ++i)
        bv[i] += (obs[k * dim + i] - bm[i]) * (obs[k * dim + i] - bm[i]);
    for (int i = 0; i < dim; ++i) bv[i] /= n;
    const double total = count_ + n;
    for (int i = 0; i < dim; ++i) {
      const double delta = bm[i] - mean_[i];
      const double m2 = var_[i] * count_ + bv[i] * n + delta * delta * count_ * n / total;
      mean_[i] += delta * n / total;
      var_[i] = m2 / total;
    }
    count_ = total;
  }

  // In place, `n` observations of `dim` values each, contiguous.
  void normalize(float* obs, long n) const {
    const size_t dim = mean_.size();
    for (long k = 0; k < n; ++k)
      for (size_t i = 0; i < dim; ++i) {
        const double z = (obs[k * dim + i] - mean_[i]) / std::sqrt(var_[i] + eps_);
        obs[k * dim + i] = static_cast<float>(std::clamp(z, -clip_, clip_));
      }
  }

  const std::vector<double>& mean() const { return mean_; }
  const std::vector<double>& var() const { return var_; }
  double eps() const { return eps_; }
  double clip() const { return clip_; }

  void save(BinaryWriter* w) const {
    w->put_vector(mean_);
    w->put_vector(var_);
    w->put(count_);
  }
  void load(BinaryReader* r) {
    mean_ = r->get_vector<double>();
    var_ = r->get_vector<double>();
    count_ = r->get<double>();
  }

 private:
  std::vector<double> mean_, var_;
  double count_ = 1e-4;
  double eps_ = 1e-8, clip_ = 10.0;
};

}  // namespace evade::sac
