#include "lagrange_multiplier.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lc::agent {

LagrangeSettings LagrangeSettings::of(const PasacConfig& config) {
  LagrangeSettings s;
  s.cost_limit = config.pid.cost_limit;
  s.lambda_init = config.pid.lambda_init;
  s.lambda_max = config.pid.lambda_max;
  s.lambda_lr = config.lag.lambda_lr;
  s.beta1 = config.adam_beta1;
  s.beta2 = config.adam_beta2;
  s.eps = config.adam_eps;
  return s;
}

void LagrangeSettings::validate() const {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("invalid Lagrange multiplier settings: " + what);
  };
  require(std::isfinite(cost_limit) && cost_limit >= 0, "pid.cost_limit must be a finite number >= 0");
  require(std::isfinite(lambda_init) && lambda_init >= 0, "pid.lambda_init must be a finite number >= 0");
  require(!std::isnan(lambda_max) && lambda_max >= lambda_init,
          "pid.lambda_max must be a number >= pid.lambda_init (" + std::to_string(lambda_init) + "), got " +
              std::to_string(lambda_max));
  require(std::isfinite(lambda_lr) && lambda_lr > 0, "lag.lambda_lr must be a finite number > 0");
  require(std::isfinite(beta1) && beta1 >= 0 && beta1 < 1, "adam_beta1 must be in [0, 1)");
  require(std::isfinite(beta2) && beta2 >= 0 && beta2 < 1, "adam_beta2 must be in [0, 1)");
  require(std::isfinite(eps) && eps > 0, "adam_eps must be a finite number > 0");
}

namespace {
const LagrangeSettings& validated(const LagrangeSettings& settings) {
  settings.validate();
  return settings;
}
}  // namespace

LagrangeMultiplier::LagrangeMultiplier(const LagrangeSettings& settings) : settings_(validated(settings)) {
  state_.lambda = settings.lambda_init;
}

double LagrangeMultiplier::update(double jc) {
  if (!std::isfinite(jc))
    throw std::invalid_argument("LagrangeMultiplier::update: Jc is not finite (" + std::to_string(jc) + ")");
  const LagrangeSettings& s = settings_;
  // Gradient of the loss -lambda (Jc - d) with respect to lambda.
  const double gradient = s.cost_limit - jc;
  ++state_.steps;
  state_.first_moment = s.beta1 * state_.first_moment + (1.0 - s.beta1) * gradient;
  state_.second_moment = s.beta2 * state_.second_moment + (1.0 - s.beta2) * gradient * gradient;
  const double t = static_cast<double>(state_.steps);
  const double bias_correction1 = 1.0 - std::pow(s.beta1, t);
  const double bias_correction2 = 1.0 - std::pow(s.beta2, t);
  const double denominator = std::sqrt(state_.second_moment) / std::sqrt(bias_correction2) + s.eps;
  const double stepped = state_.lambda - s.lambda_lr / bias_correction1 * state_.first_moment / denominator;
  state_.lambda = std::min(s.lambda_max, std::max(0.0, stepped));
  return state_.lambda;
}

void LagrangeMultiplier::set_state(const LagrangeState& state) {
  if (!std::isfinite(state.lambda) || state.lambda < 0 || state.lambda > settings_.lambda_max)
    throw std::invalid_argument("Lagrange multiplier state: lambda " + std::to_string(state.lambda) +
                                " is not in [0, pid.lambda_max = " + std::to_string(settings_.lambda_max) + "]");
  if (!std::isfinite(state.first_moment) || !std::isfinite(state.second_moment) || state.second_moment < 0)
    throw std::invalid_argument("Lagrange multiplier state: Adam's moments must be finite, the second >= 0");
  state_ = state;
}

}  // namespace lc::agent
