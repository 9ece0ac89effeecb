// The single-precision loops of a gradient step that are not matrix products: Adam, Polyak averaging,
// bias and ReLU passes. Each one is compiled for AVX-512, for AVX2 + FMA and for baseline x86-64 and the
// loader picks the widest one the CPU runs (float_kernels.cpp). Results may differ from the scalar loops in
// the last bit (fused multiply-adds), never more.
#pragma once

#include <cstddef>

namespace lc::agent::nn::kernels {

// Adam (torch.optim.Adam): m = b1 m + (1-b1) g; v = b2 v + (1-b2) g^2; p -= step_size m / (sqrt(v)/sqrt_bc2 + eps),
// for n entries of p, g, m, v (no aliasing). step_size = lr / (1 - b1^t), sqrt_bc2 = sqrt(1 - b2^t).
void adam_step(float* p, const float* g, float* m, float* v, std::ptrdiff_t n, float step_size, float sqrt_bc2,
               float b1, float one_minus_b1, float b2, float one_minus_b2, float eps);

// adam_step, then Polyak averaging of target towards the new p (target = keep target + tau p) in the same pass.
void adam_step_polyak(float* p, const float* g, float* m, float* v, float* target, std::ptrdiff_t n, float step_size,
                      float sqrt_bc2, float b1, float one_minus_b1, float b2, float one_minus_b2, float eps, float keep,
                      float tau);

// Polyak averaging: target = keep target + tau online, for n entries.
void polyak(float* target, const float* online, std::ptrdiff_t n, float keep, float tau);

// y(:, j) += b for the n columns of y (rows x n, leading dim rows); then max(., 0) where relu.
void add_bias_columns(const float* b, int rows, int n, float* y, bool relu);

// db = sum over the n columns of dy (rows x n, leading dim rows).
void sum_columns(const float* dy, int rows, int n, float* db);

// delta[i] = 0 where act[i] <= 0, for n contiguous entries (act is the ReLU output).
void relu_backward(const float* act, float* delta, std::ptrdiff_t n);

// delta column j (width entries) masked by act column cols[j], for j < m.
void relu_backward_columns(const float* act, const int* cols, int m, int width, float* delta);

// Widest output layer narrow_backward_relu takes, and the most weights (out x in) it takes.
inline constexpr int kNarrowMaxOut = 8;
inline constexpr int kNarrowMaxWeights = 8192;

// dx = (W^T dy) .* (act > 0) for a narrow layer: W (out x in, column-major, out <= kNarrowMaxOut,
// out * in <= kNarrowMaxWeights), dy (out x n), dx (in x n); column j of act is cols[j] (all columns in
// order when cols is null). One pass over act and dx instead of a GEMM with inner size out and a ReLU pass.
void narrow_backward_relu(const float* w, int out, int in, const float* dy, int n, const float* act, const int* cols,
                          float* dx);

// Name of the instruction set the loader picked ("avx512", "avx2", "baseline"); for logs and benchmarks.
const char* instruction_set();

}  // namespace lc::agent::nn::kernels
