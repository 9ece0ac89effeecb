#include "critic_reading.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lc::agent {

std::vector<CriticReading> read_critics(const PasacAgent& agent, std::span<const double> raw_state,
                                        int steps_to_decision, const std::vector<double>& accels_mps2) {
  const PasacConfig& config = agent.config();
  const auto dim = static_cast<std::size_t>(config.state_dim);
  if (raw_state.size() != dim)
    throw std::invalid_argument("read_critics: state has " + std::to_string(raw_state.size()) + " entries, expected " +
                                std::to_string(dim));
  for (std::size_t i = 0; i < dim; ++i)
    if (!std::isfinite(raw_state[i]))
      throw std::invalid_argument("read_critics: state[" + std::to_string(i) + "] is not finite");
  const double low = config.accel_bias - config.accel_scale, high = config.accel_bias + config.accel_scale;
  for (double a : accels_mps2)
    if (!std::isfinite(a) || a < low || a > high)
      throw std::invalid_argument("read_critics: acceleration " + std::to_string(a) + " m/s^2 is outside [" +
                                  std::to_string(low) + ", " + std::to_string(high) + "]");
  const int n = static_cast<int>(accels_mps2.size());
  const int sd = config.input_dim();  // row of the action input, after the state and the phase input
  // (input_dim + 1) x n: the scaled state and phase in every column, the action feature in the last row, as
  // ReplayBuffer::gather and the critic pass write them.
  nn::Matrix<float> input(sd + 1, n);
  std::vector<float> scaled(dim);
  agent.normalizer().apply(raw_state.data(), scaled.data());
  const double phase = phase_feature(config.phase_input, steps_to_decision);  // checks the range
  for (int j = 0; j < n; ++j) {
    for (std::size_t i = 0; i < dim; ++i) input(static_cast<Eigen::Index>(i), j) = scaled[i];
    if (sd > config.state_dim) input(config.state_dim, j) = static_cast<float>(phase);
    const double a = accels_mps2[static_cast<std::size_t>(j)];
    input(sd, j) = static_cast<float>(config.critic_action_scaled ? (a - config.accel_bias) / config.accel_scale : a);
  }
  const auto& learner = agent.learner();
  nn::MlpWorkspace<float> ws1, ws2, wsc;
  ws1.resize(learner.q1.sizes(), n);
  ws2.resize(learner.q2.sizes(), n);
  learner.q1.forward(input, ws1);
  learner.q2.forward(input, ws2);
  if (config.uses_cost()) {
    wsc.resize(learner.qc.sizes(), n);
    learner.qc.forward(input, wsc);
  }
  std::vector<CriticReading> out(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    auto& r = out[static_cast<std::size_t>(j)];
    r.accel_mps2 = accels_mps2[static_cast<std::size_t>(j)];
    r.q_keep = std::min(ws1.output()(0, j), ws2.output()(0, j));
    r.q_change = std::min(ws1.output()(1, j), ws2.output()(1, j));
    if (config.uses_cost()) {
      r.qc_keep = wsc.output()(0, j);
      r.qc_change = wsc.output()(1, j);
    }
  }
  return out;
}

LaneChoiceReading read_lane_choice(const PasacAgent& agent, Policy& actor, std::span<const double> raw_state,
                                   int steps_to_decision) {
  const ActorReading a = actor.read(raw_state, true, steps_to_decision);
  const CriticReading c = read_critics(agent, raw_state, steps_to_decision, {a.deterministic.accel_mps2}).front();
  const PasacConfig& config = agent.config();
  const double lambda = config.uses_cost() ? agent.lambda() : 0.0;
  LaneChoiceReading r;
  r.accel_mps2 = a.deterministic.accel_mps2;
  r.p_change = a.p_change;
  r.v_keep = c.q_keep - lambda * c.qc_keep;
  r.v_change = c.q_change - lambda * c.qc_change;
  r.target_p_change = change_probability(r.v_keep / config.alpha, r.v_change / config.alpha);
  return r;
}

}  // namespace lc::agent
