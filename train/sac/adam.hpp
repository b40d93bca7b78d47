// Adam (Kingma & Ba) with PyTorch's update rule and defaults: beta1 0.9, beta2 0.999, eps 1e-8,
// bias-corrected moments, p -= lr * m_hat / (sqrt(v_hat) + eps).
#pragma once

#include <cmath>
#include <vector>

#include "sac/mlp.hpp"

namespace evade::sac {

struct AdamOptions {
  double lr = 3e-4;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
};

template <class S>
class Adam {
 public:
  Adam() = default;
  Adam(const Mlp<S>& net, AdamOptions options) : options_(options) {
    for (const Linear<S>& l : net.layers) {
      mW_.push_back(Mat<S>::Zero(l.W.rows(), l.W.cols()));
      vW_.push_back(mW_.back());
      mb_.push_back(Vec<S>::Zero(l.b.size()));
      vb_.push_back(mb_.back());
    }
  }

  // One step on the gradients stored in the network's layers.
  void step(Mlp<S>* net) {
    ++t_;
    const S b1 = S(options_.beta1), b2 = S(options_.beta2);
    const S bc1 = S(1 - std::pow(options_.beta1, t_)), bc2 = S(1 - std::pow(options_.beta2, t_));
    const S step_size = S(options_.lr) / bc1, sqrt_bc2 = std::sqrt(bc2), eps = S(options_.eps);
    for (size_t i = 0; i < net->layers.size(); ++i) {
      Linear<S>& l = net->layers[i];
      update(l.W.data(), l.gW.data(), mW_[i].data(), vW_[i].data(), l.W.size(), b1, b2, step_size,
             sqrt_bc2, eps);
      update(l.b.data(), l.gb.data(), mb_[i].data(), vb_[i].data(), l.b.size(), b1, b2, step_size,
             sqrt_bc2, eps);
    }
  }

  long steps() const { return t_; }
  // State access for checkpoints.
  const std::vector<Mat<S>>& mW() const { return mW_; }
  const std::vector<Mat<S>>& vW() const { return vW_; }
  const std::vector<Vec<S>>& mb() const { return mb_; }
  const std::vector<Vec<S>>& vb() const { return vb_; }
  long t() const { return t_; }
  std::vector<Mat<S>>& mW() { return mW_; }
  std::vector<Mat<S>>& vW() { return vW_; }
  std::vector<Vec<S>>& mb() { return mb_; }
  std::vector<Vec<S>>& vb() { return vb_; }
  long& t() { return t_; }

 private:
  static void update(S* p, const S* g, S* m, S* v, Eigen::Index n, S b1, S b2, S step_size,
                     S sqrt_bc2, S eps) {
    for (Eigen::Index k = 0; k < n; ++k) {
      m[k] = b1 * m[k] + (S(1) - b1) * g[k];
      v[k] = b2 * v[k] + (S(1) - b2) * g[k] * g[k];
      p[k] -= step_size * m[k] / (std::sqrt(v[k]) / sqrt_bc2 + eps);
    }
  }

  AdamOptions options_;
  std::vector<Mat<S>> mW_, vW_;
  std::vector<Vec<S>> mb_, vb_;
  long t_ = 0;
};

// Adam for one scalar parameter (SAC's log entropy coefficient).
struct ScalarAdam {
  AdamOptions options;
  double m = 0.0, v = 0.0;
  long t = 0;
  void step(double* p, double g) {
    ++t;
    m = options.beta1 * m + (1 - options.beta1) * g;
    v = options.beta2 * v + (1 - options.beta2) * g * g;
    const double bc1 = 1 - std::pow(options.beta1, t), bc2 = 1 - std::pow(options.beta2, t);
    *p -= options.lr / bc1 * m / (std::sqrt(v) / std::sqrt(bc2) + options.eps);
  }
};

}  // namespace evade::sac
