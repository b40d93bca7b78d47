// Mlp: a fully connected ReLU network with a hand-written backward pass, on Eigen.
//
// Activations are [features x batch] column-major matrices, so every layer is one GEMM
// (W [out x in] * X [in x batch]). Templated on the scalar: float for training, double for the
// gradient tests. Initialisation follows PyTorch's nn.Linear default (U(-1/sqrt(in), 1/sqrt(in))
// for weights and biases), as SB3's SAC uses. A float network can do its products in bf16
// (set_bf16, bf16_matmul.hpp); without it they are Eigen's fp32 GEMMs.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <type_traits>
#include <vector>

#include "sac/bf16_matmul.hpp"
#include "sim/rng.hpp"

namespace evade::sac {

template <class S>
using Mat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
template <class S>
using Vec = Eigen::Matrix<S, Eigen::Dynamic, 1>;

template <class S>
struct Linear {
  Mat<S> W;   // [out x in]
  Vec<S> b;   // [out]
  Mat<S> gW;  // gradients, same shapes
  Vec<S> gb;
};

// A network's Bf16Matmul, or none (fp32). A copy of a network gets its own (the scratch is per
// network, and copies such as the target critics run on other threads).
class Bf16Slot {
 public:
  Bf16Slot() = default;
  Bf16Slot(const Bf16Slot& o) : p_(o.p_ ? std::make_unique<Bf16Matmul>() : nullptr) {}
  Bf16Slot& operator=(const Bf16Slot& o) {
    if (this != &o) p_ = o.p_ ? std::make_unique<Bf16Matmul>() : nullptr;
    return *this;
  }
  Bf16Slot(Bf16Slot&&) = default;
  Bf16Slot& operator=(Bf16Slot&&) = default;
  void set(bool on) { p_ = on ? std::make_unique<Bf16Matmul>() : nullptr; }
  Bf16Matmul* get() const { return p_.get(); }

 private:
  std::unique_ptr<Bf16Matmul> p_;
};

template <class S>
class Mlp {
 public:
  Mlp() = default;
  // sizes = {in, hidden..., out}; ReLU after every layer but the last unless relu_on_last.
  Mlp(const std::vector<int>& sizes, bool relu_on_last) : relu_on_last_(relu_on_last) {
    if (sizes.size() < 2) throw std::invalid_argument("Mlp needs at least input and output sizes");
    for (size_t i = 0; i + 1 < sizes.size(); ++i) {
      Linear<S> l;
      l.W = Mat<S>::Zero(sizes[i + 1], sizes[i]);
      l.b = Vec<S>::Zero(sizes[i + 1]);
      l.gW = l.W;
      l.gb = l.b;
      layers.push_back(l);
    }
    inputs_.resize(layers.size());
    outputs_.resize(layers.size());
  }

  void init_pytorch_default(Rng& rng) {
    for (Linear<S>& l : layers) {
      const double bound = 1.0 / std::sqrt(static_cast<double>(l.W.cols()));
      for (Eigen::Index k = 0; k < l.W.size(); ++k)
        l.W.data()[k] = static_cast<S>(rng.uniform(-bound, bound));
      for (Eigen::Index k = 0; k < l.b.size(); ++k)
        l.b[k] = static_cast<S>(rng.uniform(-bound, bound));
    }
  }

  // Products in bf16 from now on (true) or in Eigen's fp32 (false); float networks only.
  void set_bf16(bool on) {
    if (on && !std::is_same<S, float>::value)
      throw std::invalid_argument("Mlp::set_bf16: bf16 products are for float networks");
    bf16_.set(on);
  }
  bool bf16() const { return bf16_.get() != nullptr; }

  int in_dim() const { return static_cast<int>(layers.front().W.cols()); }
  int out_dim() const { return static_cast<int>(layers.back().W.rows()); }

  // Y = f(X) for X [in x batch]; keeps what backward() needs.
  const Mat<S>& forward(const Mat<S>& X) {
    const Mat<S>* x = &X;
    for (size_t i = 0; i < layers.size(); ++i) {
      inputs_[i] = x;
      Mat<S>& y = outputs_[i];
      product(layers[i].W, false, *x, false, &y);
      y.colwise() += layers[i].b;
      if (relu(i)) y = y.cwiseMax(S(0));
      x = &y;
    }
    return outputs_.back();
  }

  // Given dL/dY of the last forward(), accumulates nothing: overwrites the layer gradients
  // (when weight_grads) and writes dL/dX (when dX is not null).
  void backward(const Mat<S>& dY, bool weight_grads, Mat<S>* dX) {
    delta_ = dY;
    for (size_t i = layers.size(); i-- > 0;) {
      if (relu(i)) delta_ = (outputs_[i].array() > S(0)).select(delta_, S(0));
      if (weight_grads) {
        product(delta_, false, *inputs_[i], true, &layers[i].gW);
        layers[i].gb = delta_.rowwise().sum();
      }
      if (i > 0 || dX) {
        Mat<S>& next = i > 0 ? scratch_ : *dX;
        product(layers[i].W, true, delta_, false, &next);
        if (i > 0) delta_.swap(scratch_);
      }
    }
  }

  std::vector<Linear<S>> layers;

 private:
  bool relu(size_t i) const { return i + 1 < layers.size() || relu_on_last_; }

  // *c = op(a) op(b) in the passes' three forms a b, a b^T, a^T b: Eigen's GEMM, or the bf16
  // products.
  void product(const Mat<S>& a, bool ta, const Mat<S>& b, bool tb, Mat<S>* c) {
    if constexpr (std::is_same<S, float>::value) {
      if (Bf16Matmul* m = bf16_.get()) {
        const Eigen::Index rows = ta ? a.cols() : a.rows(), inner = ta ? a.rows() : a.cols();
        const Eigen::Index cols = tb ? b.rows() : b.cols();
        c->resize(rows, cols);
        m->multiply(a.data(), ta, b.data(), tb, static_cast<int>(rows), static_cast<int>(cols),
                    static_cast<int>(inner), c->data());
        return;
      }
    }
    if (ta)
      c->noalias() = a.transpose() * b;
    else if (tb)
      c->noalias() = a * b.transpose();
    else
      c->noalias() = a * b;
  }
  bool relu_on_last_ = false;
  std::vector<const Mat<S>*> inputs_;
  std::vector<Mat<S>> outputs_;
  Mat<S> delta_, scratch_;
  Bf16Slot bf16_;
};

// Polyak averaging target <- tau * source + (1 - tau) * target.
template <class S>
void polyak_update(const Mlp<S>& source, Mlp<S>* target, S tau) {
  for (size_t i = 0; i < source.layers.size(); ++i) {
    target->layers[i].W = tau * source.layers[i].W + (S(1) - tau) * target->layers[i].W;
    target->layers[i].b = tau * source.layers[i].b + (S(1) - tau) * target->layers[i].b;
  }
}

}  // namespace evade::sac
