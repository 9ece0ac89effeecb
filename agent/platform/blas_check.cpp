#include "blas_check.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "nn/gemm.hpp"
#include "rng.hpp"

namespace lc::platform {

namespace {

namespace nn = agent::nn;
using agent::Rng;

// Element (i, j) of op(X) for column-major X with leading dimension ld.
inline double at(const std::vector<float>& x, int ld, bool trans, int i, int j) {
  return trans ? x[static_cast<std::size_t>(i) * ld + j] : x[static_cast<std::size_t>(j) * ld + i];
}

void fill(std::vector<float>& v, Rng& rng) {
  for (auto& x : v) x = static_cast<float>(rng.uniform(-1.0, 1.0));
}

void record(BlasCheckResult& r, double err, const std::string& what) {
  if (err > r.max_rel_error) {
    r.max_rel_error = err;
    r.worst = what;
  }
}

// One sgemm of op(A) (m x k) op(B) (k x n) against the loop.
void check_gemm(BlasCheckResult& r, Rng& rng, bool ta, bool tb, int m, int n, int k, bool corrupt) {
  const int lda = ta ? k : m, ldb = tb ? n : k;
  std::vector<float> a(static_cast<std::size_t>(m) * k), b(static_cast<std::size_t>(k) * n),
      c(static_cast<std::size_t>(m) * n, 0.0f);
  fill(a, rng);
  fill(b, rng);
  nn::gemm(ta, tb, m, n, k, 1.0f, a.data(), lda, b.data(), ldb, 0.0f, c.data(), m);
  if (corrupt) c[c.size() / 2] += 1.0f;
  double err = 0.0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < m; ++i) {
      double want = 0.0;
      for (int p = 0; p < k; ++p) want += at(a, lda, ta, i, p) * at(b, ldb, tb, p, j);
      const double got = c[static_cast<std::size_t>(j) * m + i];
      const double e = std::isfinite(got) ? std::abs(got - want) / (std::abs(want) + 1.0) : INFINITY;
      if (e > err) err = e;
    }
  char what[64];
  std::snprintf(what, sizeof(what), "sgemm %c%c %dx%dx%d", ta ? 'T' : 'N', tb ? 'T' : 'N', m, n, k);
  record(r, err, what);
}

// One sgemv y = A^T x for A (m x n) against the loop.
void check_gemv(BlasCheckResult& r, Rng& rng, int m, int n) {
  std::vector<float> a(static_cast<std::size_t>(m) * n), x(static_cast<std::size_t>(m)), y(static_cast<std::size_t>(n));
  fill(a, rng);
  fill(x, rng);
  nn::gemv_transposed(m, n, 1.0f, a.data(), m, x.data(), 0.0f, y.data());
  double err = 0.0;
  for (int j = 0; j < n; ++j) {
    double want = 0.0;
    for (int i = 0; i < m; ++i) want += static_cast<double>(a[static_cast<std::size_t>(j) * m + i]) * x[static_cast<std::size_t>(i)];
    const double e = std::isfinite(y[static_cast<std::size_t>(j)]) ? std::abs(y[static_cast<std::size_t>(j)] - want) / (std::abs(want) + 1.0) : INFINITY;
    if (e > err) err = e;
  }
  char what[48];
  std::snprintf(what, sizeof(what), "sgemv T %dx%d", m, n);
  record(r, err, what);
}

}  // namespace

BlasCheckResult blas_self_check() {
  constexpr double kTolerance = 1e-4;
  const char* inject = std::getenv("LC_BLAS_CHECK_INJECT_ERROR");
  const bool corrupt = inject != nullptr && std::string(inject) == "1";
  BlasCheckResult r;
  Rng rng(12345);
  // Forward (W x), the weight gradient (dY X^T) and the input gradient (W^T dY) of a 256-wide layer on a batch
  // of 256, the 12-wide input layer and the narrow heads.
  check_gemm(r, rng, false, false, 256, 256, 256, false);
  check_gemm(r, rng, false, true, 256, 256, 256, false);
  check_gemm(r, rng, true, false, 256, 256, 256, corrupt);
  check_gemm(r, rng, false, false, 256, 256, 12, false);
  check_gemm(r, rng, false, true, 256, 12, 256, false);
  check_gemm(r, rng, false, false, 4, 256, 256, false);
  check_gemm(r, rng, true, false, 256, 256, 2, false);
  check_gemv(r, rng, 256, 256);
  check_gemv(r, rng, 2, 256);
  r.ok = r.max_rel_error <= kTolerance;
  return r;
}

}  // namespace lc::platform
