#include "actuator.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace lc {

bool valid_lag_alpha(double alpha) { return std::isfinite(alpha) && alpha > 0.0 && alpha <= 1.0; }

double lagged_accel(double prev_accel_mps2, double commanded_accel_mps2, double alpha) {
  if (!valid_lag_alpha(alpha))
    throw std::invalid_argument("accel_lag_alpha " + std::to_string(alpha) + " is not in (0, 1]");
  if (!std::isfinite(prev_accel_mps2) || !std::isfinite(commanded_accel_mps2))
    throw std::invalid_argument("lagged_accel: accelerations must be finite");
  // No lag: the command itself, bit for bit (a_{t-1} + 1 (a - a_{t-1}) can differ from a in its last bit).
  if (alpha == kNoLagAlpha) return commanded_accel_mps2;
  return prev_accel_mps2 + alpha * (commanded_accel_mps2 - prev_accel_mps2);
}

}  // namespace lc
