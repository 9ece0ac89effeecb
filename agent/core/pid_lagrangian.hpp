// PID Lagrange multiplier (docs/design_choices.md, Agent): lambda from the constraint error e = Jc - d.
#pragma once

#include "pasac_config.hpp"

namespace lc::agent {

// Internal state, exposed for logging and checkpoints.
struct PidState {
  double integral = 0.0;  // I (positional: already multiplied by Ki; incremental: sum of errors)
  double previous_jc = 0.0;  // Jc of the previous update (0 before the first, as OmniSafe)
  double lambda = 0.0;    // current multiplier, >= 0
  std::uint64_t updates = 0;  // update() calls so far
};

class PidLagrangian {
 public:
  // Starts at lambda = lambda_init; positional starts I = lambda_init (OmniSafe), incremental I = 0.
  explicit PidLagrangian(const PidConfig& config);

  // One update from the mean episode cost jc (cost units); returns the new lambda.
  //   positional:  I = max(0, I + Ki e);  lambda = max(0, Kp e + I + Kd max(0, jc - previous_jc))
  //   incremental: I += e;  lambda = max(0, lambda + Kp e + Ki I + Kd (jc - previous_jc))
  double update(double jc);

  // Current multiplier.
  double lambda() const { return state_.lambda; }
  // Full state (I, previous Jc, lambda, update count).
  const PidState& state() const { return state_; }
  // Restores a state saved with state().
  void set_state(const PidState& state) { state_ = state; }
  // Gains and limit.
  const PidConfig& config() const { return config_; }

 private:
  PidConfig config_;  // gains, limit, form
  PidState state_;    // I, previous Jc, lambda
};

}  // namespace lc::agent
