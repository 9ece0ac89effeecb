// Lagrange multiplier by gradient ascent (PASAC-Lag; Ha et al. 2020, OmniSafe's SACLag): lambda is a parameter
// that Adam moves on the loss -lambda (Jc - d), then clamped to [0, lambda_max].
#pragma once

#include <cstdint>

#include "pasac_config.hpp"

namespace lc::agent {

// What the multiplier needs from the learner's config.
struct LagrangeSettings {
  double cost_limit = 0.0;     // d: allowed mean episode cost (undiscounted), cost units (pid.cost_limit)
  double lambda_init = 0.001;  // lambda before the first update, in [0, lambda_max] (pid.lambda_init)
  double lambda_max = kUnboundedLambda;  // upper bound of lambda, >= lambda_init, may be +infinity (pid.lambda_max)
  double lambda_lr = 1e-4;     // Adam step size, lambda per update (lag.lambda_lr)
  double beta1 = 0.9;          // Adam first-moment decay (agent's adam_beta1)
  double beta2 = 0.999;        // Adam second-moment decay (agent's adam_beta2)
  double eps = 1e-8;           // Adam denominator offset, cost units (agent's adam_eps)

  // The settings of a learner's config.
  static LagrangeSettings of(const PasacConfig& config);
  // Throws std::invalid_argument naming a setting out of range.
  void validate() const;
};

// Internal state, exposed for logging and checkpoints.
struct LagrangeState {
  double lambda = 0.0;         // current multiplier, in [0, lambda_max]
  double first_moment = 0.0;   // Adam's m of the loss gradient d(-lambda (Jc - d))/d lambda = d - Jc, cost units
  double second_moment = 0.0;  // Adam's v of that gradient, cost units^2
  std::uint64_t steps = 0;     // Adam steps (= update() calls) so far
};

class LagrangeMultiplier {
 public:
  // Starts at lambda = lambda_init with Adam's moments at 0; throws std::invalid_argument on bad settings.
  explicit LagrangeMultiplier(const LagrangeSettings& settings);

  // One Adam step (torch.optim.Adam semantics) on -lambda (jc - d) from the mean episode cost jc (cost units),
  // then lambda = clamp(lambda, 0, lambda_max); returns the new lambda. Throws std::invalid_argument on a
  // non-finite jc.
  double update(double jc);

  // Current multiplier.
  double lambda() const { return state_.lambda; }
  // Full state (lambda, Adam's moments, step count).
  const LagrangeState& state() const { return state_; }
  // Restores a state saved with state(); throws std::invalid_argument if a value is non-finite, lambda is
  // outside [0, lambda_max] or the second moment is negative.
  void set_state(const LagrangeState& state);
  // Limit, bounds and Adam constants.
  const LagrangeSettings& settings() const { return settings_; }

 private:
  LagrangeSettings settings_;  // limit, bounds, Adam constants
  LagrangeState state_;        // lambda and Adam's moments
};

}  // namespace lc::agent
