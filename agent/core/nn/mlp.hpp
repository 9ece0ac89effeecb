// Multi-layer perceptron (Linear -> ReLU -> ... -> Linear) with explicit forward and backward passes.
// One column per sample. All parameters live in one contiguous vector (weights column-major, then bias,
// layer by layer) so that Adam and Polyak averaging are single loops; gradients use the same layout.
#pragma once

#include <Eigen/Dense>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "rng.hpp"

namespace lc::agent::nn {

template <class T>
using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;  // column-major
template <class T>
using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
template <class T>
using RowArray = Eigen::Array<T, 1, Eigen::Dynamic>;  // one entry per sample

// Activations and back-propagated errors of one MLP evaluation, allocated once for a batch size.
template <class T>
struct MlpWorkspace {
  std::vector<Matrix<T>> act;    // act[l]: output of layer l, (sizes[l+1] x batch); ReLU applied if hidden
  std::vector<Matrix<T>> delta;  // delta[l]: dLoss/d(pre-activation of layer l), (sizes[l+1] x batch)
  int batch = 0;                 // number of columns the buffers hold

  // Allocates buffers for an MLP with these layer sizes and this many samples.
  void resize(const std::vector<int>& sizes, int batch_size) {
    const std::size_t layers = sizes.size() - 1;
    act.resize(layers);
    delta.resize(layers);
    for (std::size_t l = 0; l < layers; ++l) {
      act[l].resize(sizes[l + 1], batch_size);
      delta[l].resize(sizes[l + 1], batch_size);
    }
    batch = batch_size;
  }
  // Network output of the last forward pass, (out x batch).
  const Matrix<T>& output() const { return act.back(); }
  // Where the caller writes dLoss/d(output) before a backward pass, (out x batch).
  Matrix<T>& output_grad() { return delta.back(); }
};

template <class T>
class Mlp {
 public:
  using MatrixMap = Eigen::Map<Matrix<T>>;
  using ConstMatrixMap = Eigen::Map<const Matrix<T>>;
  using VectorMap = Eigen::Map<Vector<T>>;
  using ConstVectorMap = Eigen::Map<const Vector<T>>;

  Mlp() = default;
  // Builds a network with layer sizes {in, hidden..., out}; parameters zero until initialised.
  explicit Mlp(std::vector<int> sizes) : sizes_(std::move(sizes)) {
    if (sizes_.size() < 2) throw std::invalid_argument("Mlp: need at least input and output sizes");
    Eigen::Index offset = 0;
    for (std::size_t l = 0; l + 1 < sizes_.size(); ++l) {
      if (sizes_[l] <= 0 || sizes_[l + 1] <= 0) throw std::invalid_argument("Mlp: layer sizes must be > 0");
      weight_offset_.push_back(offset);
      offset += static_cast<Eigen::Index>(sizes_[l]) * sizes_[l + 1];
      bias_offset_.push_back(offset);
      offset += sizes_[l + 1];
    }
    params_ = Vector<T>::Zero(offset);
  }

  // Layer sizes {in, hidden..., out}.
  const std::vector<int>& sizes() const { return sizes_; }
  // Number of Linear layers.
  int num_layers() const { return static_cast<int>(sizes_.size()) - 1; }
  // Input width.
  int in_size() const { return sizes_.front(); }
  // Output width.
  int out_size() const { return sizes_.back(); }
  // Number of scalar parameters.
  Eigen::Index num_params() const { return params_.size(); }
  // All parameters, (num_params).
  Vector<T>& params() { return params_; }
  const Vector<T>& params() const { return params_; }

  // Weight of layer l, (sizes[l+1] x sizes[l]).
  ConstMatrixMap weight(int l) const { return ConstMatrixMap(params_.data() + weight_offset_[l], sizes_[l + 1], sizes_[l]); }
  MatrixMap weight(int l) { return MatrixMap(params_.data() + weight_offset_[l], sizes_[l + 1], sizes_[l]); }
  // Bias of layer l, (sizes[l+1]).
  ConstVectorMap bias(int l) const { return ConstVectorMap(params_.data() + bias_offset_[l], sizes_[l + 1]); }
  VectorMap bias(int l) { return VectorMap(params_.data() + bias_offset_[l], sizes_[l + 1]); }
  // Weight-gradient view of layer l inside a gradient vector of this layout, (sizes[l+1] x sizes[l]).
  MatrixMap weight_of(Vector<T>& flat, int l) const { return MatrixMap(flat.data() + weight_offset_[l], sizes_[l + 1], sizes_[l]); }
  // Bias-gradient view of layer l inside a gradient vector of this layout, (sizes[l+1]).
  VectorMap bias_of(Vector<T>& flat, int l) const { return VectorMap(flat.data() + bias_offset_[l], sizes_[l + 1]); }
  // Offset of layer l's bias in the flat parameter vector.
  Eigen::Index bias_offset(int l) const { return bias_offset_[l]; }
  // Offset of layer l's weight in the flat parameter vector.
  Eigen::Index weight_offset(int l) const { return weight_offset_[l]; }

  // PyTorch's nn.Linear default: weight and bias ~ U(-1/sqrt(in), 1/sqrt(in)) (kaiming-uniform, a = sqrt(5)).
  void init_pytorch_default(Rng& rng) {
    for (int l = 0; l < num_layers(); ++l) {
      const double bound = 1.0 / std::sqrt(static_cast<double>(sizes_[l]));
      auto w = weight(l);
      for (Eigen::Index j = 0; j < w.cols(); ++j)
        for (Eigen::Index i = 0; i < w.rows(); ++i) w(i, j) = static_cast<T>(rng.uniform(-bound, bound));
      auto b = bias(l);
      for (Eigen::Index i = 0; i < b.size(); ++i) b(i) = static_cast<T>(rng.uniform(-bound, bound));
    }
  }

  // Forward pass: x (in x batch) -> ws.output() (out x batch); ws must be sized for x.cols().
  template <class Input>
  void forward(const Eigen::MatrixBase<Input>& x, MlpWorkspace<T>& ws) const {
    const int layers = num_layers();
    for (int l = 0; l < layers; ++l) {
      Matrix<T>& out = ws.act[l];
      out.colwise() = bias(l);
      if (l == 0) out.noalias() += weight(l) * x;
      else out.noalias() += weight(l) * ws.act[l - 1];
      if (l + 1 < layers) out = out.cwiseMax(T(0));
    }
  }

  // Backward pass for weight gradients: from ws.output_grad() (out x batch) writes dLoss/dparams into
  // grads (num_params); x is the forward input (in x batch). No input gradient is formed.
  template <class Input>
  void backward_params(const Eigen::MatrixBase<Input>& x, MlpWorkspace<T>& ws, Vector<T>& grads) const {
    for (int l = num_layers() - 1; l >= 0; --l) {
      if (l == 0) weight_of(grads, l).noalias() = ws.delta[l] * x.transpose();
      else weight_of(grads, l).noalias() = ws.delta[l] * ws.act[l - 1].transpose();
      bias_of(grads, l).noalias() = ws.delta[l].rowwise().sum();
      if (l > 0) propagate_hidden(ws, l);
    }
  }

  // Backward pass for one input row only: from ws.output_grad() writes dLoss/dx(row, :) into
  // row_grad (1 x batch). No weight gradients are formed.
  void backward_input_row(MlpWorkspace<T>& ws, int row, RowArray<T>& row_grad) const {
    for (int l = num_layers() - 1; l > 0; --l) propagate_hidden(ws, l);
    row_grad.matrix().noalias() = weight(0).col(row).transpose() * ws.delta[0];
  }

 private:
  // delta[l-1] = (W_l^T delta[l]) .* relu'(act[l-1]).
  void propagate_hidden(MlpWorkspace<T>& ws, int l) const {
    ws.delta[l - 1].noalias() = weight(l).transpose() * ws.delta[l];
    ws.delta[l - 1].array() *= (ws.act[l - 1].array() > T(0)).template cast<T>();
  }

  std::vector<int> sizes_;                    // {in, hidden..., out}
  std::vector<Eigen::Index> weight_offset_;   // start of layer l's weight in params_
  std::vector<Eigen::Index> bias_offset_;     // start of layer l's bias in params_
  Vector<T> params_;                          // all parameters, (num_params)
};

}  // namespace lc::agent::nn
