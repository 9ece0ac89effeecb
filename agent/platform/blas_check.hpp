// A quick check of OpenBLAS's single-precision kernels against plain loops, on the shapes the networks use
// (256-wide layers, a 256-transition batch, the 12-wide input and the 2- and 4-wide heads), with every
// transpose the learner calls. Run before the agent trusts kernels it chose itself (blas_kernel.hpp).
#pragma once

#include <string>

namespace lc::platform {

// Outcome of blas_self_check().
struct BlasCheckResult {
  bool ok = true;              // every product within tolerance
  double max_rel_error = 0.0;  // largest |blas - loop| / (|loop| + 1) over all products
  std::string worst;           // the product with that error, e.g. "sgemm NT 256x256x256"
};

// Compares sgemm and sgemv with double-precision loops on random inputs; ok when every element agrees to
// within 1e-4 relative. Takes a few milliseconds. LC_BLAS_CHECK_INJECT_ERROR=1 corrupts one result (to test
// the fallback path).
BlasCheckResult blas_self_check();

}  // namespace lc::platform
