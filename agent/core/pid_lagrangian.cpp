#include "pid_lagrangian.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lc::agent {

PidLagrangian::PidLagrangian(const PidConfig& config) : config_(config) {
  state_.lambda = config.lambda_init;
  state_.integral = config.form == PidForm::kPositional ? config.lambda_init : 0.0;
}

double PidLagrangian::update(double jc) {
  if (!std::isfinite(jc)) throw std::invalid_argument("PidLagrangian::update: Jc is not finite (" + std::to_string(jc) + ")");
  const double error = jc - config_.cost_limit;
  const double derivative = jc - state_.previous_jc;
  if (config_.form == PidForm::kPositional) {
    state_.integral = std::max(0.0, state_.integral + config_.ki * error);
    state_.lambda = std::max(0.0, config_.kp * error + state_.integral + config_.kd * std::max(0.0, derivative));
  } else {
    state_.integral += error;
    state_.lambda = std::max(0.0, state_.lambda + config_.kp * error + config_.ki * state_.integral + config_.kd * derivative);
  }
  state_.previous_jc = jc;
  ++state_.updates;
  return state_.lambda;
}

}  // namespace lc::agent
