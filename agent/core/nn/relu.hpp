// ReLU: forward max(z, 0) and its backward pass, which zeroes the error where the activation is 0.
#pragma once

#include <Eigen/Core>

#include <type_traits>

#include "nn/float_kernels.hpp"

namespace lc::agent::nn {

// max(z, 0).
template <class T>
inline T relu_value(T z) {
  return z > T(0) ? z : T(0);
}

// delta[i] = 0 where act[i] <= 0 (act is the ReLU output), for n contiguous entries.
template <class T>
inline void relu_backward(const T* act, T* delta, Eigen::Index n) {
  if constexpr (std::is_same_v<T, float>) {
    kernels::relu_backward(act, delta, n);
    return;
  }
  for (Eigen::Index i = 0; i < n; ++i) delta[i] = act[i] > T(0) ? delta[i] : T(0);
}

// Column-gathered variant: delta column j (width entries) is masked by act column cols[j], j < m.
template <class T>
inline void relu_backward_columns(const T* act, const int* cols, int m, int width, T* delta) {
  if constexpr (std::is_same_v<T, float>) {
    kernels::relu_backward_columns(act, cols, m, width, delta);
    return;
  }
  for (int j = 0; j < m; ++j) {
    relu_backward(act + static_cast<Eigen::Index>(cols[j]) * width, delta + static_cast<Eigen::Index>(j) * width, width);
  }
}

}  // namespace lc::agent::nn
