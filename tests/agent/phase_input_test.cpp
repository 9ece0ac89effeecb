// The decision-phase input (agent.phase_input): its values, that it reaches the actor and the critics, and
// that the replay buffer, checkpoints and policy files keep it.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "agent_fixture.hpp"

namespace lc::agent {
namespace {

using test::temp_path;
using test::tiny_agent_config;

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

PasacConfig phase_config(PhaseInput phase) {
  PasacConfig c = tiny_agent_config(Algorithm::kPasacPidLag);
  c.phase_input = phase;
  return c;
}

TEST(PhaseInput, FeatureValuesAndNames) {
  EXPECT_EQ(phase_input_width(PhaseInput::kNone), 0);
  EXPECT_EQ(phase_input_width(PhaseInput::kMask), 1);
  EXPECT_EQ(phase_input_width(PhaseInput::kCountdown), 1);
  EXPECT_EQ(phase_feature(PhaseInput::kMask, 0), 1.0);
  EXPECT_EQ(phase_feature(PhaseInput::kCountdown, 0), 0.0);
  for (int steps = 1; steps < kDecisionPeriodSteps; ++steps) {
    EXPECT_EQ(phase_feature(PhaseInput::kMask, steps), 0.0);
    EXPECT_DOUBLE_EQ(phase_feature(PhaseInput::kCountdown, steps), steps / 10.0);
  }
  EXPECT_DOUBLE_EQ(phase_feature(PhaseInput::kCountdown, 9), 0.9);
  EXPECT_THROW(phase_feature(PhaseInput::kCountdown, 10), std::invalid_argument);
  EXPECT_THROW(phase_feature(PhaseInput::kMask, -1), std::invalid_argument);
  for (const PhaseInput p : {PhaseInput::kNone, PhaseInput::kMask, PhaseInput::kCountdown})
    EXPECT_EQ(parse_phase_input(phase_input_name(p)), p);
  try {
    parse_phase_input("phase");
    ADD_FAILURE() << "accepted phase_input \"phase\"";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("phase_input 'phase'"), std::string::npos) << e.what();
  }
  PasacConfig c;
  c.phase_input = static_cast<PhaseInput>(3);
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

TEST(PhaseInput, NetworksGrowByOneInput) {
  const PasacConfig none = phase_config(PhaseInput::kNone), mask = phase_config(PhaseInput::kMask);
  EXPECT_EQ(none.actor_sizes().front(), 10);
  EXPECT_EQ(none.critic_sizes().front(), 11);
  EXPECT_EQ(mask.actor_sizes().front(), 11);
  EXPECT_EQ(mask.critic_sizes().front(), 12);
  PasacAgent agent(phase_config(PhaseInput::kCountdown), test::state_low(), test::state_high());
  EXPECT_EQ(agent.learner().actor.in_size(), 11);
  EXPECT_EQ(agent.learner().q1.in_size(), 12);
  EXPECT_EQ(agent.learner().qc_target.in_size(), 12);
}

// The deterministic a_c the actor gives for [scaled s; feature], computed here with the network's forward pass.
double forward_accel(const PasacAgent& agent, const std::array<double, 10>& s, double feature) {
  nn::Matrix<float> x(11, 1);
  agent.normalizer().apply(s.data(), x.data());
  x(10, 0) = static_cast<float>(feature);
  nn::MlpWorkspace<float> ws;
  ws.resize(agent.learner().actor.sizes(), 1);
  agent.learner().actor.forward(x, ws);
  const PasacConfig& c = agent.config();
  return c.accel_bias + c.accel_scale * std::tanh(static_cast<double>(ws.output()(0, 0)));
}

TEST(PhaseInput, TheFeatureReachesTheActorWhenActing) {
  const std::array<double, 10> s{5, 50, 5, 50, 5, 50, 5, 50, 5, 0};
  for (const PhaseInput phase : {PhaseInput::kMask, PhaseInput::kCountdown}) {
    PasacAgent agent(phase_config(phase), test::state_low(), test::state_high());
    Rng data(2);
    test::feed(agent, 40, data);
    for (int i = 0; i < 3; ++i) agent.update();
    Policy policy = agent.make_policy();
    Rng rng(1);
    for (const int steps : {0, 3, 9}) {
      const double expected = forward_accel(agent, s, phase_feature(phase, steps));
      EXPECT_EQ(agent.act(s, steps == 0, true, steps).accel_mps2, expected) << phase_input_name(phase);
      EXPECT_EQ(policy.act(s, steps == 0, true, rng, steps).accel_mps2, agent.act(s, steps == 0, true, steps).accel_mps2);
    }
    // A changed phase changes the output.
    EXPECT_NE(agent.act(s, true, true, 0).accel_mps2, agent.act(s, true, true, 5).accel_mps2) << phase_input_name(phase);
    EXPECT_THROW(agent.act(s, true, true, 10), std::invalid_argument);
  }
  // Without the input the phase is ignored.
  PasacAgent none(phase_config(PhaseInput::kNone), test::state_low(), test::state_high());
  EXPECT_EQ(none.act(s, true, true, 0).accel_mps2, none.act(s, true, true, 5).accel_mps2);
}

TEST(PhaseInput, ReplayKeepsThePhaseOfSAndSNext) {
  ReplayBuffer buffer(16, 10, 3);
  Rng rng(5);
  std::array<double, 10> s{}, s2{};
  for (int i = 0; i < 12; ++i) {
    for (int k = 0; k < 10; ++k) s[k] = s2[k] = i;
    Transition t;
    t.state = s;
    t.next_state = s2;
    t.lane_change_allowed = i % 10 == 0;
    t.next_lane_change_allowed = (i + 1) % 10 == 0;
    t.steps_to_decision = (10 - i % 10) % 10;
    t.next_steps_to_decision = (10 - (i + 1) % 10) % 10;
    buffer.add(t);
  }
  const ObsNormalizer identity(std::vector<double>(10, 0.0), std::vector<double>(10, 1.0), false);
  std::vector<std::int64_t> slots{0, 1, 5, 9, 10, 11};
  for (const PhaseInput phase : {PhaseInput::kNone, PhaseInput::kMask, PhaseInput::kCountdown}) {
    Batch<float> batch;
    buffer.gather(slots, identity, batch, phase);
    ASSERT_EQ(batch.state.rows(), 10 + phase_input_width(phase));
    for (int j = 0; j < static_cast<int>(slots.size()); ++j) {
      const int i = static_cast<int>(slots[static_cast<std::size_t>(j)]);
      EXPECT_EQ(batch.state(0, j), static_cast<float>(i));
      EXPECT_EQ(batch.allowed(j), i % 10 == 0 ? 1.0f : 0.0f);
      EXPECT_EQ(batch.next_allowed(j), (i + 1) % 10 == 0 ? 1.0f : 0.0f);
      if (phase == PhaseInput::kNone) continue;
      EXPECT_EQ(batch.state(10, j), static_cast<float>(phase_feature(phase, (10 - i % 10) % 10))) << i;
      EXPECT_EQ(batch.next_state(10, j), static_cast<float>(phase_feature(phase, (10 - (i + 1) % 10) % 10))) << i;
    }
  }
  Transition bad;
  bad.state = s;
  bad.next_state = s2;
  bad.next_steps_to_decision = 10;
  EXPECT_THROW(buffer.add(bad), std::invalid_argument);
}

TEST(PhaseInput, CheckpointAndPolicyFileKeepTheSetting) {
  PasacAgent agent(phase_config(PhaseInput::kCountdown), test::state_low(), test::state_high());
  Rng data(6);
  test::feed(agent, 40, data);
  for (int i = 0; i < 4; ++i) agent.update();
  const std::string ck = temp_path("phase.ckpt"), path = temp_path("phase.lcp");
  agent.save_checkpoint(ck, true);
  const auto loaded = PasacAgent::load_checkpoint(ck);
  EXPECT_EQ(loaded->config().phase_input, PhaseInput::kCountdown);
  // The replayed phase survives the checkpoint: the same update follows on both.
  const UpdateMetrics a = agent.update(), b = loaded->update();
  EXPECT_EQ(a.critic.qf1_loss, b.critic.qf1_loss);
  EXPECT_EQ(a.actor.actor_loss, b.actor.actor_loss);
  EXPECT_TRUE(agent.learner().actor.params() == loaded->learner().actor.params());
  // A run without the input refuses the checkpoint, naming the setting.
  PasacAgent none(phase_config(PhaseInput::kNone), test::state_low(), test::state_high());
  try {
    none.restore_checkpoint(ck);
    ADD_FAILURE() << "restored a countdown checkpoint into an agent without the phase input";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("phase_input countdown does not match this agent's none"), std::string::npos)
        << e.what();
  }
  agent.export_policy(path);
  Policy policy = Policy::load(path);
  EXPECT_EQ(policy.heads().phase_input, PhaseInput::kCountdown);
  EXPECT_EQ(policy.actor().in_size(), 11);
  Rng rng(1);
  const std::array<double, 10> s{5, 50, 5, 50, 5, 50, 5, 50, 5, 0};
  for (int steps = 0; steps < 10; ++steps)
    EXPECT_EQ(policy.act(s, steps == 0, true, rng, steps).accel_mps2, agent.act(s, steps == 0, true, steps).accel_mps2);
  // A version-3 policy file (without the phase input and version 5's shield and lag fields) loads as "none".
  none.export_policy(path);
  const std::string bytes = read_bytes(path);
  constexpr std::size_t kHeader = 8 + 4 + 8 + 8;
  write_container_atomic(path, "LCPOLICY", 3, bytes.substr(kHeader, bytes.size() - kHeader - 4 - (1 + 8 + 8 + 8)));
  const Policy old = Policy::load(path);
  EXPECT_EQ(old.heads().phase_input, PhaseInput::kNone);
  EXPECT_TRUE(old.actor().params() == none.learner().actor.params());
  std::filesystem::remove(ck);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace lc::agent
