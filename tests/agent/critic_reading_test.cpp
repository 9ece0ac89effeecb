// read_critics against a reference assembled here from the documented layout: the state scaled from
// [state_low, state_high] to [-1, 1], then the phase input, then the action as (a_c - b) / k, into the twin
// critics (their minimum) and the cost critic.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "agent_fixture.hpp"
#include "critic_reading.hpp"

namespace lc::agent {
namespace {

using test::state_high;
using test::state_low;
using test::tiny_agent_config;

// Q1, Q2 and Qc at one input column (input_dim + 1) built by hand.
std::array<std::array<double, 2>, 3> reference(const PasacAgent& agent, const std::array<double, 10>& s,
                                                double phase, double accel) {
  const auto& c = agent.config();
  nn::Matrix<float> x(c.input_dim() + 1, 1);
  const auto lo = state_low(), hi = state_high();
  for (int i = 0; i < 10; ++i) x(i, 0) = static_cast<float>(2.0 * (s[i] - lo[i]) / (hi[i] - lo[i]) - 1.0);
  if (c.input_dim() > 10) x(10, 0) = static_cast<float>(phase);
  x(c.input_dim(), 0) = static_cast<float>((accel - c.accel_bias) / c.accel_scale);
  std::array<std::array<double, 2>, 3> q{};
  const nn::Mlp<float>* nets[3] = {&agent.learner().q1, &agent.learner().q2, &agent.learner().qc};
  for (int k = 0; k < 3; ++k) {
    nn::MlpWorkspace<float> ws;
    ws.resize(nets[k]->sizes(), 1);
    nets[k]->forward(x, ws);
    q[k] = {ws.output()(0, 0), ws.output()(1, 0)};
  }
  return q;
}

TEST(CriticReading, MatchesTheGradientStepsLayout) {
  PasacConfig config = tiny_agent_config(Algorithm::kPasacPidLag);
  config.phase_input = PhaseInput::kCountdown;
  PasacAgent agent(config, state_low(), state_high());
  const std::array<double, 10> s{13.0, 40.0, 16.5, 20.0, 13.3, 23.8, 12.9, 147.0, 14.75, -0.03};
  const std::vector<double> accels{-9.8, -3.0, 0.0, 5.0};
  const auto readings = read_critics(agent, s, 4, accels);
  ASSERT_EQ(readings.size(), accels.size());
  for (std::size_t j = 0; j < accels.size(); ++j) {
    const auto q = reference(agent, s, 0.4, accels[j]);
    EXPECT_EQ(readings[j].accel_mps2, accels[j]);
    EXPECT_NEAR(readings[j].q_keep, std::min(q[0][0], q[1][0]), 1e-6);
    EXPECT_NEAR(readings[j].q_change, std::min(q[0][1], q[1][1]), 1e-6);
    EXPECT_NEAR(readings[j].qc_keep, q[2][0], 1e-6);
    EXPECT_NEAR(readings[j].qc_change, q[2][1], 1e-6);
  }
  // The action and the phase reach the critics.
  EXPECT_NE(readings[0].q_keep, readings[3].q_keep);
  EXPECT_NE(read_critics(agent, s, 0, {0.0})[0].q_keep, readings[2].q_keep);
}

TEST(CriticReading, PasacHasNoCostCriticAndBadInputIsRefused) {
  PasacAgent agent(tiny_agent_config(Algorithm::kPasac), state_low(), state_high());
  std::array<double, 10> s{};
  const auto r = read_critics(agent, s, 0, {1.0});
  EXPECT_EQ(r[0].qc_keep, 0.0);
  EXPECT_EQ(r[0].qc_change, 0.0);
  EXPECT_THROW(read_critics(agent, s, 0, {5.5}), std::invalid_argument);   // above b + k
  EXPECT_THROW(read_critics(agent, std::vector<double>(9, 0.0), 0, {0.0}), std::invalid_argument);
  s[3] = std::nan("");
  EXPECT_THROW(read_critics(agent, s, 0, {0.0}), std::invalid_argument);
}

TEST(CriticReading, LaneChoiceIsTheActorsAndItsCriticsSoftGreedyTarget) {
  PasacConfig config = tiny_agent_config(Algorithm::kPasacPidLag);
  config.pid.lambda_init = 0.8;
  PasacAgent agent(config, state_low(), state_high());
  ASSERT_GT(agent.lambda(), 0.0);
  Policy actor = agent.make_policy();
  const std::array<double, 10> s{13.0, 40.0, 16.5, 20.0, 13.3, 23.8, 12.9, 147.0, 14.75, -0.03};
  const ActorReading a = actor.read(s, true, 0);
  const LaneChoiceReading r = read_lane_choice(agent, actor, s, 0);
  EXPECT_EQ(r.accel_mps2, a.deterministic.accel_mps2);
  EXPECT_EQ(r.p_change, a.p_change);
  const auto q = reference(agent, s, 0.0, r.accel_mps2);
  const double lam = agent.lambda();
  EXPECT_NEAR(r.v_keep, std::min(q[0][0], q[1][0]) - lam * q[2][0], 1e-6);
  EXPECT_NEAR(r.v_change, std::min(q[0][1], q[1][1]) - lam * q[2][1], 1e-6);
  const double target = 1.0 / (1.0 + std::exp((r.v_keep - r.v_change) / agent.config().alpha));
  EXPECT_NEAR(r.target_p_change, target, 1e-12);
  EXPECT_GT(r.target_p_change, 0.0);
  EXPECT_LT(r.target_p_change, 1.0);
  // PASAC's values have no cost term.
  PasacAgent pasac(tiny_agent_config(Algorithm::kPasac), state_low(), state_high());
  Policy pasac_actor = pasac.make_policy();
  const LaneChoiceReading rp = read_lane_choice(pasac, pasac_actor, s, 0);
  const auto qp = read_critics(pasac, s, 0, {rp.accel_mps2}).front();
  EXPECT_EQ(rp.v_keep, qp.q_keep);
  EXPECT_EQ(rp.v_change, qp.q_change);
}

}  // namespace
}  // namespace lc::agent
