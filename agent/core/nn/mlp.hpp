// Multi-layer perceptron (Linear -> ReLU -> ... -> Linear) with explicit forward and backward passes.
// One column per sample. All parameters live in one contiguous vector (weights column-major, then bias,
// layer by layer) so that Adam and Polyak averaging are single loops; gradients use the same layout.
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "nn/gemm.hpp"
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
  void forward(const Eigen::Ref<const Matrix<T>>& x, MlpWorkspace<T>& ws) const {
    const int layers = num_layers();
    const int n = static_cast<int>(x.cols());
    check_shapes(x, ws);
    for (int l = 0; l < layers; ++l) {
      Matrix<T>& out = ws.act[l];
      const int rows = sizes_[l + 1], cols = sizes_[l];
      const T* in = l == 0 ? x.data() : ws.act[l - 1].data();
      const int ld_in = l == 0 ? static_cast<int>(x.outerStride()) : cols;
      gemm(false, false, rows, n, cols, T(1), weight_ptr(l), rows, in, ld_in, T(0), out.data(), rows);
      const T* b = params_.data() + bias_offset_[l];
      const bool hidden = l + 1 < layers;
      for (int j = 0; j < n; ++j) {
        T* col = out.data() + static_cast<Eigen::Index>(j) * rows;
        if (hidden) {
          for (int r = 0; r < rows; ++r) col[r] = std::max(col[r] + b[r], T(0));
        } else {
          for (int r = 0; r < rows; ++r) col[r] += b[r];
        }
      }
    }
  }

  // Backward pass for weight gradients: from ws.output_grad() (out x batch) writes dLoss/dparams into
  // grads (num_params); x is the forward input (in x batch). No input gradient is formed. Hidden deltas
  // go to scratch's buffers if given (a workspace of the same shape), else to ws's own.
  void backward_params(const Eigen::Ref<const Matrix<T>>& x, MlpWorkspace<T>& ws, Vector<T>& grads,
                       MlpWorkspace<T>* scratch = nullptr) const {
    const int n = static_cast<int>(x.cols());
    check_shapes(x, ws);
    for (int l = num_layers() - 1; l >= 0; --l) {
      const int rows = sizes_[l + 1], cols = sizes_[l];
      const T* in = l == 0 ? x.data() : ws.act[l - 1].data();
      const int ld_in = l == 0 ? static_cast<int>(x.outerStride()) : cols;
      const T* delta = delta_of(ws, scratch, l).data();
      // dW (rows x cols) = delta (rows x n) in^T (n x cols).
      gemm(false, true, rows, cols, n, T(1), delta, rows, in, ld_in, T(0), grads.data() + weight_offset_[l], rows);
      // db = delta summed over samples.
      T* db = grads.data() + bias_offset_[l];
      for (int r = 0; r < rows; ++r) db[r] = T(0);
      for (int j = 0; j < n; ++j) {
        const T* col = delta + static_cast<Eigen::Index>(j) * rows;
        for (int r = 0; r < rows; ++r) db[r] += col[r];
      }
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
      const int rows = sizes_[l + 1], width = sizes_[l];
      T* prev = scratch.delta[l - 1].data();
      gemm(true, false, width, m, rows, T(1), weight_ptr(l), rows, upper, rows, T(0), prev, width);
      const T* act = ws.act[l - 1].data();
      for (int j = 0; j < m; ++j) {
        const T* a = act + static_cast<Eigen::Index>(cols[j]) * width;
        T* p = prev + static_cast<Eigen::Index>(j) * width;
        for (int r = 0; r < width; ++r) p[r] = a[r] > T(0) ? p[r] : T(0);
      }
      upper = prev;
    }
    const int width0 = sizes_[1];
    const T* w0 = weight_ptr(0) + static_cast<Eigen::Index>(row) * width0;  // column `row` of W_0
    for (int j = 0; j < m; ++j) {
      const T* d = upper + static_cast<Eigen::Index>(j) * width0;
      T sum = T(0);
      for (int r = 0; r < width0; ++r) sum += w0[r] * d[r];
      row_grad(cols[j]) += sum;
    }
  }

  // Backward pass for one input row only: from ws.output_grad() writes dLoss/dx(row, :) into
  // row_grad (1 x batch). No weight gradients are formed. Hidden deltas as in backward_params.
  void backward_input_row(MlpWorkspace<T>& ws, int row, RowArray<T>& row_grad, MlpWorkspace<T>* scratch = nullptr) const {
    const int n = ws.batch;
    for (int l = num_layers() - 1; l > 0; --l) propagate_hidden(ws, scratch, l, n);
    row_grad.matrix().noalias() = weight(0).col(row).transpose() * delta_of(ws, scratch, 0);
  }

 private:
  // Throws std::invalid_argument when x or ws do not fit this network.
  void check_shapes(const Eigen::Ref<const Matrix<T>>& x, const MlpWorkspace<T>& ws) const {
    if (x.rows() != sizes_.front() || x.cols() != ws.batch || ws.act.size() + 1 != sizes_.size())
      throw std::invalid_argument("Mlp: input (" + std::to_string(x.rows()) + " x " + std::to_string(x.cols()) +
                                  ") or workspace (batch " + std::to_string(ws.batch) + ") does not fit the network (input " +
                                  std::to_string(sizes_.front()) + ")");
  }
  const T* weight_ptr(int l) const { return params_.data() + weight_offset_[l]; }

  // Delta buffer of layer l: the output gradient is always ws's; hidden ones scratch's if given.
  Matrix<T>& delta_of(MlpWorkspace<T>& ws, MlpWorkspace<T>* scratch, int l) const {
    if (scratch == nullptr || l == num_layers() - 1) return ws.delta[l];
    return scratch->delta[l];
  }

  // delta[l-1] (in x n) = (W_l^T delta[l]) .* relu'(act[l-1]).
  void propagate_hidden(MlpWorkspace<T>& ws, MlpWorkspace<T>* scratch, int l, int n) const {
    const int rows = sizes_[l + 1], cols = sizes_[l];
    T* prev = delta_of(ws, scratch, l - 1).data();
    gemm(true, false, cols, n, rows, T(1), weight_ptr(l), rows, delta_of(ws, scratch, l).data(), rows, T(0), prev, cols);
    const T* act = ws.act[l - 1].data();
    const Eigen::Index size = static_cast<Eigen::Index>(cols) * n;
    for (Eigen::Index i = 0; i < size; ++i) prev[i] = act[i] > T(0) ? prev[i] : T(0);
  }

  std::vector<int> sizes_;                    // {in, hidden..., out}
  std::vector<Eigen::Index> weight_offset_;   // start of layer l's weight in params_
  std::vector<Eigen::Index> bias_offset_;     // start of layer l's bias in params_
  Vector<T> params_;                          // all parameters, (num_params)
};

}  // namespace lc::agent::nn
