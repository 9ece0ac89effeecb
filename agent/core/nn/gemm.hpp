// Column-major GEMM C = alpha op(A) op(B) + beta C (and the transposed GEMV) straight through the Fortran BLAS (OpenBLAS), so that
// beta = 0 needs no prior zeroing and no temporary is formed. Eigen declares sgemm_/dgemm_ under EIGEN_USE_BLAS.
#pragma once

#include <Eigen/Dense>

#ifndef EIGEN_USE_BLAS
#error "agent_core needs EIGEN_USE_BLAS (OpenBLAS backend)"
#endif

namespace lc::agent::nn {

// C (m x n, leading dim ldc) = alpha op(A) op(B) + beta C; op(A) is (m x k), op(B) is (k x n).
inline void gemm(bool trans_a, bool trans_b, int m, int n, int k, float alpha, const float* a, int lda, const float* b,
                 int ldb, float beta, float* c, int ldc) {
  const char ta = trans_a ? 'T' : 'N', tb = trans_b ? 'T' : 'N';
  sgemm_(&ta, &tb, &m, &n, &k, &alpha, a, &lda, b, &ldb, &beta, c, &ldc);
}

// Double-precision overload (gradient checks).
inline void gemm(bool trans_a, bool trans_b, int m, int n, int k, double alpha, const double* a, int lda,
                 const double* b, int ldb, double beta, double* c, int ldc) {
  const char ta = trans_a ? 'T' : 'N', tb = trans_b ? 'T' : 'N';
  dgemm_(&ta, &tb, &m, &n, &k, &alpha, a, &lda, b, &ldb, &beta, c, &ldc);
}

// y (n) = alpha A^T x + beta y for A (m x n, leading dim lda) and x (m): one dot product per column of A.
inline void gemv_transposed(int m, int n, float alpha, const float* a, int lda, const float* x, float beta, float* y) {
  const char t = 'T';
  const int one = 1;
  sgemv_(&t, &m, &n, &alpha, a, &lda, x, &one, &beta, y, &one);
}

// Double-precision overload (gradient checks).
inline void gemv_transposed(int m, int n, double alpha, const double* a, int lda, const double* x, double beta,
                            double* y) {
  const char t = 'T';
  const int one = 1;
  dgemv_(&t, &m, &n, &alpha, a, &lda, x, &one, &beta, y, &one);
}

}  // namespace lc::agent::nn
