// PID Lagrange multiplier (docs/design_choices.md, Agent): lambda from the constraint error e = Jc - d.
#pragma once

#include <cstdint>
#include <vector>

#include "pasac_config.hpp"

namespace lc::agent {

// Internal state, exposed for logging and checkpoints.
struct PidState {
  double integral = 0.0;  // I (positional: already multiplied by Ki; incremental: sum of errors)
  double previous_jc = 0.0;  // smoothed Jc c of the previous update (Jc itself when delta_d_ema_alpha = 0;
                             // 0 before the first, as OmniSafe)
  double p_ema = 0.0;     // smoothed error p of the P term (e itself when delta_p_ema_alpha = 0; 0 before the first)
  std::vector<double> d_history;  // the smoothed Jc of the updates before previous_jc, oldest first, at most
                                  // d_delay_updates - 1 values (empty with the default delay of 1)
  double lambda = 0.0;    // current multiplier, in [0, lambda_max]
  std::uint64_t updates = 0;  // update() calls so far
};

class PidLagrangian {
 public:
  // Starts at lambda = lambda_init; positional starts I = lambda_init (OmniSafe), incremental I = 0.
  explicit PidLagrangian(const PidConfig& config);

  // One update from the mean episode cost jc (cost units); returns the new lambda. With
  //   p = a_p p + (1 - a_p) e,  c = a_d c + (1 - a_d) jc,  D = c - (c of d_delay_updates updates ago, or the
  //   oldest one kept while fewer updates have run; 0 before the first):
  //   positional:  I = max(0, I + Ki e);  lambda = max(0, Kp p + I + Kd max(0, D))
  //   incremental: I += e;  lambda = max(0, lambda + Kp p + Ki I + Kd D)
  // then lambda = min(lambda, lambda_max) (I is not clamped). With the defaults (a_p = a_d = 0, delay 1) p = e and D = jc - previous jc.
  double update(double jc);

  // Current multiplier.
  double lambda() const { return state_.lambda; }
  // Full state (I, smoothed terms, D history, lambda, update count).
  const PidState& state() const { return state_; }
  // Restores a state saved with state(); throws std::invalid_argument if its D history is longer than the
  // delay allows or holds a non-finite value.
  void set_state(const PidState& state);
  // Gains and limit.
  const PidConfig& config() const { return config_; }

 private:
  PidConfig config_;  // gains, limit, form, smoothing
  PidState state_;    // I, smoothed terms, D history, lambda
};

}  // namespace lc::agent
