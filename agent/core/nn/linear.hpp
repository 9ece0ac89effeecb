// Fully connected layer y = W x + b on column-per-sample matrices. The layer is a view: its weight
// (out x in, column-major) and bias (out) live at fixed offsets of a flat parameter vector owned by the
// network, and its gradients at the same offsets of a gradient vector.
#pragma once

#include <Eigen/Dense>

#include <type_traits>

#include "nn/float_kernels.hpp"
#include "nn/gemm.hpp"
#include "nn/relu.hpp"

namespace lc::agent::nn {

template <class T>
struct Linear {
  int in = 0;                       // input width
  int out = 0;                      // output width
  Eigen::Index weight_offset = 0;   // start of W (out x in) in the flat vector
  Eigen::Index bias_offset = 0;     // start of b (out) in the flat vector

  // Number of parameters (weights and bias).
  Eigen::Index num_params() const { return static_cast<Eigen::Index>(in) * out + out; }

  // y (out x n, leading dim out) = W x + b, then ReLU if relu; x is (in x n) with leading dim ld_x.
  void forward(const T* params, const T* x, int ld_x, int n, T* y, bool relu) const {
    gemm(false, false, out, n, in, T(1), params + weight_offset, out, x, ld_x, T(0), y, out);
    add_bias_columns(params + bias_offset, n, y, relu);
  }

  // dW = dy x^T and db = sum over samples of dy, written into grads at this layer's offsets;
  // dy is (out x n, leading dim out), x (in x n, leading dim ld_x).
  void backward_params(const T* x, int ld_x, int n, const T* dy, T* grads) const {
    gemm(false, true, out, in, n, T(1), dy, out, x, ld_x, T(0), grads + weight_offset, out);
    T* db = grads + bias_offset;
    if constexpr (std::is_same_v<T, float>) {
      kernels::sum_columns(dy, out, n, db);
    } else {
      for (int r = 0; r < out; ++r) db[r] = T(0);
      for (int j = 0; j < n; ++j) {
        const T* col = dy + static_cast<Eigen::Index>(j) * out;
        for (int r = 0; r < out; ++r) db[r] += col[r];
      }
    }
  }

  // dx (in x n, leading dim in) = W^T dy; dy is (out x n, leading dim out).
  void backward_input(const T* params, const T* dy, int n, T* dx) const {
    gemm(true, false, in, n, out, T(1), params + weight_offset, out, dy, out, T(0), dx, in);
  }

  // dx (in x n) = (W^T dy) .* relu'(x) for the layer below's ReLU output x: column j of x is act column
  // cols[j] (column j when cols is null); act has leading dim in, dy (out x n) leading dim out.
  void backward_input_relu(const T* params, const T* dy, int n, const T* act, const int* cols, T* dx) const {
    if constexpr (std::is_same_v<T, float>) {
      if (out <= kernels::kNarrowMaxOut && out * in <= kernels::kNarrowMaxWeights) {
        kernels::narrow_backward_relu(params + weight_offset, out, in, dy, n, act, cols, dx);
        return;
      }
    }
    backward_input(params, dy, n, dx);
    if (cols != nullptr) relu_backward_columns(act, cols, n, in, dx);
    else relu_backward(act, dx, static_cast<Eigen::Index>(in) * n);
  }

  // dLoss/dx(row, j) = W(:, row) . dy(:, j) for the n columns of dy (out x n), written to dx_row[j].
  void backward_input_row(const T* params, const T* dy, int n, int row, T* dx_row) const {
    const T* w = params + weight_offset + static_cast<Eigen::Index>(row) * out;
    gemv_transposed(out, n, T(1), dy, out, w, T(0), dx_row);
  }

 private:
  // y(:, j) += b for every column, with the ReLU fused into the same pass when relu.
  void add_bias_columns(const T* b, int n, T* y, bool relu) const {
    if constexpr (std::is_same_v<T, float>) {
      kernels::add_bias_columns(b, out, n, y, relu);
      return;
    }
    for (int j = 0; j < n; ++j) {
      T* col = y + static_cast<Eigen::Index>(j) * out;
      if (relu) {
        for (int r = 0; r < out; ++r) col[r] = relu_value(col[r] + b[r]);
      } else {
        for (int r = 0; r < out; ++r) col[r] += b[r];
      }
    }
  }
};

}  // namespace lc::agent::nn
