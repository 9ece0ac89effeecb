// Compiled with -fno-math-errno (agent/core/CMakeLists.txt) so that sqrt vectorises; every loop takes
// restrict pointers so that the compiler need not assume aliasing.
#include "nn/float_kernels.hpp"

#include <cmath>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define LC_KERNEL __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define LC_KERNEL
#endif

namespace lc::agent::nn::kernels {

LC_KERNEL void adam_step(float* __restrict p, const float* __restrict g, float* __restrict m, float* __restrict v,
                         std::ptrdiff_t n, float step_size, float sqrt_bc2, float b1, float one_minus_b1, float b2,
                         float one_minus_b2, float eps) {
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const float mi = b1 * m[i] + one_minus_b1 * g[i];
    const float vi = b2 * v[i] + one_minus_b2 * (g[i] * g[i]);
    m[i] = mi;
    v[i] = vi;
    p[i] -= step_size * (mi / (std::sqrt(vi) / sqrt_bc2 + eps));
  }
}

LC_KERNEL void adam_step_polyak(float* __restrict p, const float* __restrict g, float* __restrict m,
                                float* __restrict v, float* __restrict target, std::ptrdiff_t n, float step_size,
                                float sqrt_bc2, float b1, float one_minus_b1, float b2, float one_minus_b2,
                                float eps, float keep, float tau) {
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const float mi = b1 * m[i] + one_minus_b1 * g[i];
    const float vi = b2 * v[i] + one_minus_b2 * (g[i] * g[i]);
    m[i] = mi;
    v[i] = vi;
    const float pi = p[i] - step_size * (mi / (std::sqrt(vi) / sqrt_bc2 + eps));
    p[i] = pi;
    target[i] = keep * target[i] + tau * pi;
  }
}

LC_KERNEL void polyak(float* __restrict target, const float* __restrict online, std::ptrdiff_t n, float keep, float tau) {
  for (std::ptrdiff_t i = 0; i < n; ++i) target[i] = keep * target[i] + tau * online[i];
}

LC_KERNEL void add_bias_columns(const float* __restrict b, int rows, int n, float* __restrict y, bool relu) {
  for (int j = 0; j < n; ++j) {
    float* __restrict col = y + static_cast<std::ptrdiff_t>(j) * rows;
    if (relu) {
      for (int r = 0; r < rows; ++r) {
        const float z = col[r] + b[r];
        col[r] = z > 0.0f ? z : 0.0f;
      }
    } else {
      for (int r = 0; r < rows; ++r) col[r] += b[r];
    }
  }
}

LC_KERNEL void sum_columns(const float* __restrict dy, int rows, int n, float* __restrict db) {
  for (int r = 0; r < rows; ++r) db[r] = 0.0f;
  for (int j = 0; j < n; ++j) {
    const float* __restrict col = dy + static_cast<std::ptrdiff_t>(j) * rows;
    for (int r = 0; r < rows; ++r) db[r] += col[r];
  }
}

LC_KERNEL void relu_backward(const float* __restrict act, float* __restrict delta, std::ptrdiff_t n) {
  for (std::ptrdiff_t i = 0; i < n; ++i) delta[i] = act[i] > 0.0f ? delta[i] : 0.0f;
}

LC_KERNEL void relu_backward_columns(const float* __restrict act, const int* __restrict cols, int m, int width,
                                     float* __restrict delta) {
  for (int j = 0; j < m; ++j) {
    const float* __restrict a = act + static_cast<std::ptrdiff_t>(cols[j]) * width;
    float* __restrict d = delta + static_cast<std::ptrdiff_t>(j) * width;
    for (int r = 0; r < width; ++r) d[r] = a[r] > 0.0f ? d[r] : 0.0f;
  }
}

namespace {
// narrow_backward_relu's column loop for a compile-time width kOut (0: the width out, known at run time);
// wt is W^T by output row.
template <int kOut>
inline void narrow_columns(const float* __restrict wt, int out, int in, const float* __restrict dy, int n,
                           const float* __restrict act, const int* __restrict cols, float* __restrict dx) {
  const int width = kOut > 0 ? kOut : out;
  for (int j = 0; j < n; ++j) {
    const float* __restrict a = act + static_cast<std::ptrdiff_t>(cols != nullptr ? cols[j] : j) * in;
    const float* __restrict g = dy + static_cast<std::ptrdiff_t>(j) * width;
    float* __restrict d = dx + static_cast<std::ptrdiff_t>(j) * in;
    for (int r = 0; r < in; ++r) {
      float sum = 0.0f;
      for (int o = 0; o < width; ++o) sum += wt[o * in + r] * g[o];
      d[r] = a[r] > 0.0f ? sum : 0.0f;
    }
  }
}
}  // namespace

LC_KERNEL void narrow_backward_relu(const float* __restrict w, int out, int in, const float* __restrict dy, int n,
                                    const float* __restrict act, const int* __restrict cols, float* __restrict dx) {
  float wt[kNarrowMaxWeights];  // W^T by output row: wt[o * in + r] = W(o, r)
  for (int r = 0; r < in; ++r)
    for (int o = 0; o < out; ++o) wt[o * in + r] = w[r * out + o];
  if (out == 2) narrow_columns<2>(wt, out, in, dy, n, act, cols, dx);
  else if (out == 4) narrow_columns<4>(wt, out, in, dy, n, act, cols, dx);
  else narrow_columns<0>(wt, out, in, dy, n, act, cols, dx);
}

const char* instruction_set() {
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("x86-64-v4")) return "avx512";
  if (__builtin_cpu_supports("x86-64-v3")) return "avx2";
#endif
  return "baseline";
}

}  // namespace lc::agent::nn::kernels
