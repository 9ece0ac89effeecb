// Multi-layer perceptron (Linear -> ReLU -> ... -> Linear, see linear.hpp / relu.hpp) with explicit
// forward and backward passes.
// One column per sample. All parameters live in one contiguous vector (weights column-major, then bias,
// layer by layer) so that Adam and Polyak averaging are single loops; gradients use the same layout.
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "nn/linear.hpp"
#include "nn/relu.hpp"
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
  RowArray<T> row;               // per-sample scratch of input-row passes, (1 x batch)
  int batch = 0;                 // number of columns the buffers hold

  // Allocates buffers for an MLP with these layer sizes and this many samples. Without hidden_deltas only
  // the output gradient is allocated: backward passes then take the hidden deltas from a shared scratch.
  void resize(const std::vector<int>& sizes, int batch_size, bool hidden_deltas = true) {
    const std::size_t layers = sizes.size() - 1;
    act.resize(layers);
    delta.resize(layers);
    for (std::size_t l = 0; l < layers; ++l) {
      act[l].resize(sizes[l + 1], batch_size);
      if (hidden_deltas || l + 1 == layers) delta[l].resize(sizes[l + 1], batch_size);
      else delta[l].resize(0, 0);
    }
    row.resize(batch_size);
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
      Linear<T> layer;
      layer.in = sizes_[l];
      layer.out = sizes_[l + 1];
      layer.weight_offset = offset;
      layer.bias_offset = offset + static_cast<Eigen::Index>(layer.in) * layer.out;
      offset += layer.num_params();
      layers_.push_back(layer);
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
  ConstMatrixMap weight(int l) const { return ConstMatrixMap(params_.data() + layers_[l].weight_offset, sizes_[l + 1], sizes_[l]); }
  MatrixMap weight(int l) { return MatrixMap(params_.data() + layers_[l].weight_offset, sizes_[l + 1], sizes_[l]); }
  // Bias of layer l, (sizes[l+1]).
  ConstVectorMap bias(int l) const { return ConstVectorMap(params_.data() + layers_[l].bias_offset, sizes_[l + 1]); }
  VectorMap bias(int l) { return VectorMap(params_.data() + layers_[l].bias_offset, sizes_[l + 1]); }
  // Weight-gradient view of layer l inside a gradient vector of this layout, (sizes[l+1] x sizes[l]).
  MatrixMap weight_of(Vector<T>& flat, int l) const { return MatrixMap(flat.data() + layers_[l].weight_offset, sizes_[l + 1], sizes_[l]); }
  // Bias-gradient view of layer l inside a gradient vector of this layout, (sizes[l+1]).
  VectorMap bias_of(Vector<T>& flat, int l) const { return VectorMap(flat.data() + layers_[l].bias_offset, sizes_[l + 1]); }
  // Offset of layer l's bias in the flat parameter vector.
  Eigen::Index bias_offset(int l) const { return layers_[l].bias_offset; }
  // Offset of layer l's weight in the flat parameter vector.
  Eigen::Index weight_offset(int l) const { return layers_[l].weight_offset; }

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
  void forward(const Eigen::Ref<const Matrix<T>>& x, MlpWorkspace<T>& ws) const {
    check_shapes(x, ws);
    const int n = static_cast<int>(x.cols());
    const int layers = num_layers();
    for (int l = 0; l < layers; ++l) {
      const T* in = l == 0 ? x.data() : ws.act[l - 1].data();
      const int ld_in = l == 0 ? static_cast<int>(x.outerStride()) : layers_[l].in;
      layers_[l].forward(params_.data(), in, ld_in, n, ws.act[l].data(), /*relu=*/l + 1 < layers);
    }
  }

  // Backward pass for weight gradients: from ws.output_grad() (out x batch) writes dLoss/dparams into
  // grads (num_params); x is the forward input (in x batch). No input gradient is formed. Hidden deltas
  // go to scratch's buffers if given (a workspace of the same shape), else to ws's own.
  void backward_params(const Eigen::Ref<const Matrix<T>>& x, MlpWorkspace<T>& ws, Vector<T>& grads,
                       MlpWorkspace<T>* scratch = nullptr) const {
    check_shapes(x, ws);
    const int n = static_cast<int>(x.cols());
    for (int l = num_layers() - 1; l >= 0; --l) {
      const T* in = l == 0 ? x.data() : ws.act[l - 1].data();
      const int ld_in = l == 0 ? static_cast<int>(x.outerStride()) : layers_[l].in;
      layers_[l].backward_params(in, ld_in, n, delta_of(ws, scratch, l).data(), grads.data());
      if (l > 0) propagate_hidden(ws, scratch, l, n);
    }
  }

  // Backward pass for one input row and a subset of the samples: ws holds a forward pass over all samples,
  // cols[0..m) names the samples, out_grad (out x m, leading dim out) their dLoss/d(output). Adds
  // dLoss/dx(row, cols[j]) to row_grad(cols[j]). Hidden deltas use the first m columns of scratch's
  // buffers. No weight gradients; samples whose output gradient is zero cost nothing.
  void backward_input_row_columns(const MlpWorkspace<T>& ws, const int* cols, int m, const T* out_grad,
                                  MlpWorkspace<T>& scratch, int row, RowArray<T>& row_grad) const {
    if (m == 0) return;
    const T* upper = out_grad;
    for (int l = num_layers() - 1; l > 0; --l) {
      T* prev = scratch.delta[l - 1].data();
      layers_[l].backward_input_relu(params_.data(), upper, m, ws.act[l - 1].data(), cols, prev);
      upper = prev;
    }
    T* contribution = scratch.row.data();
    layers_[0].backward_input_row(params_.data(), upper, m, row, contribution);
    for (int j = 0; j < m; ++j) row_grad(cols[j]) += contribution[j];
  }

  // Backward pass for one input row only: from ws.output_grad() writes dLoss/dx(row, :) into
  // row_grad (1 x batch). No weight gradients are formed. Hidden deltas as in backward_params.
  void backward_input_row(MlpWorkspace<T>& ws, int row, RowArray<T>& row_grad, MlpWorkspace<T>* scratch = nullptr) const {
    const int n = ws.batch;
    for (int l = num_layers() - 1; l > 0; --l) propagate_hidden(ws, scratch, l, n);
    layers_[0].backward_input_row(params_.data(), delta_of(ws, scratch, 0).data(), n, row, row_grad.data());
  }

 private:
  // Throws std::invalid_argument when x or ws do not fit this network.
  void check_shapes(const Eigen::Ref<const Matrix<T>>& x, const MlpWorkspace<T>& ws) const {
    if (x.rows() != sizes_.front() || x.cols() != ws.batch || ws.act.size() + 1 != sizes_.size())
      throw std::invalid_argument("Mlp: input (" + std::to_string(x.rows()) + " x " + std::to_string(x.cols()) +
                                  ") or workspace (batch " + std::to_string(ws.batch) + ") does not fit the network (input " +
                                  std::to_string(sizes_.front()) + ")");
  }

  // Delta buffer of layer l: the output gradient is always ws's; hidden ones scratch's if given.
  Matrix<T>& delta_of(MlpWorkspace<T>& ws, MlpWorkspace<T>* scratch, int l) const {
    if (scratch == nullptr || l == num_layers() - 1) return ws.delta[l];
    return scratch->delta[l];
  }

  // delta[l-1] (in x n) = (W_l^T delta[l]) .* relu'(act[l-1]).
  void propagate_hidden(MlpWorkspace<T>& ws, MlpWorkspace<T>* scratch, int l, int n) const {
    layers_[l].backward_input_relu(params_.data(), delta_of(ws, scratch, l).data(), n, ws.act[l - 1].data(), nullptr,
                                   delta_of(ws, scratch, l - 1).data());
  }

  std::vector<int> sizes_;                    // {in, hidden..., out}
  std::vector<Linear<T>> layers_;             // layer l maps sizes[l] -> sizes[l+1]
  Vector<T> params_;                          // all parameters, (num_params)
};

}  // namespace lc::agent::nn
