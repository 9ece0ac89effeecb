#include "pid_lagrangian.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lc::agent {

PidLagrangian::PidLagrangian(const PidConfig& config) : config_(config) {
  state_.lambda = config.lambda_init;
  state_.integral = config.form == PidForm::kPositional ? config.lambda_init : 0.0;
  state_.d_history.reserve(static_cast<std::size_t>(std::max(1, config.d_delay_updates)));  // update() allocates nothing
}

void PidLagrangian::set_state(const PidState& state) {
  const auto kept = static_cast<std::size_t>(std::max(1, config_.d_delay_updates) - 1);
  if (state.d_history.size() > kept)
    throw std::invalid_argument("PID state holds " + std::to_string(state.d_history.size()) +
                                " earlier smoothed Jc values, more than pid.d_delay_updates - 1 = " + std::to_string(kept));
  for (double x : state.d_history)
    if (!std::isfinite(x)) throw std::invalid_argument("PID state holds a non-finite smoothed Jc");
  state_ = state;
  state_.d_history.reserve(kept + 1);
}

double PidLagrangian::update(double jc) {
  if (!std::isfinite(jc)) throw std::invalid_argument("PidLagrangian::update: Jc is not finite (" + std::to_string(jc) + ")");
  const double error = jc - config_.cost_limit;
  // Moving averages; a weight of 0 gives the new value itself, exactly.
  state_.p_ema = config_.delta_p_ema_alpha * state_.p_ema + (1.0 - config_.delta_p_ema_alpha) * error;
  const double smoothed = config_.delta_d_ema_alpha * state_.previous_jc + (1.0 - config_.delta_d_ema_alpha) * jc;
  const double reference = state_.d_history.empty() ? state_.previous_jc : state_.d_history.front();
  const double derivative = smoothed - reference;
  if (config_.d_delay_updates > 1) {
    state_.d_history.push_back(state_.previous_jc);
    if (state_.d_history.size() > static_cast<std::size_t>(config_.d_delay_updates - 1))
      state_.d_history.erase(state_.d_history.begin());
  }
  if (config_.form == PidForm::kPositional) {
    state_.integral = std::max(0.0, state_.integral + config_.ki * error);
    state_.lambda = std::max(0.0, config_.kp * state_.p_ema + state_.integral + config_.kd * std::max(0.0, derivative));
  } else {
    state_.integral += error;
    state_.lambda = std::max(0.0, state_.lambda + config_.kp * state_.p_ema + config_.ki * state_.integral + config_.kd * derivative);
  }
  state_.lambda = std::min(config_.lambda_max, state_.lambda);  // the integral is not clamped (as OmniSafe's penalty_max)
  state_.previous_jc = smoothed;
  ++state_.updates;
  return state_.lambda;
}

}  // namespace lc::agent
