// The ego's actuator: a first-order lag between the commanded and the executed acceleration (pure, no I/O).
#pragma once

namespace lc {

// Lag factor that executes the command itself (no lag); the accepted factors are (0, kNoLagAlpha].
inline constexpr double kNoLagAlpha = 1.0;  // dimensionless

// True when alpha is a lag factor the environment serves: a finite number in (0, 1].
bool valid_lag_alpha(double alpha);

// Executed acceleration a_t = a_{t-1} + alpha (a_cmd - a_{t-1}), m/s^2; alpha 1 returns a_cmd exactly.
// Throws std::invalid_argument when alpha is not in (0, 1] or an acceleration is not finite.
double lagged_accel(double prev_accel_mps2, double commanded_accel_mps2, double alpha);

}  // namespace lc
