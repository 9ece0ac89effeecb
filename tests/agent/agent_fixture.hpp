// A small PasacAgent fed with random transitions, for checkpoint and resume tests.
#pragma once

#include <array>
#include <filesystem>
#include <string>

#include "pasac_agent.hpp"
#include "temp_dir.hpp"

namespace lc::agent::test {

inline std::vector<double> state_low() { return {0, 0, 0, 0, 0, 0, 0, 0, 0, -9.8}; }
inline std::vector<double> state_high() { return {16.67, 200, 16.67, 200, 16.67, 200, 16.67, 200, 16.67, 5.0}; }

// Small nets so that the tests run in milliseconds.
inline PasacConfig tiny_agent_config(Algorithm algorithm) {
  PasacConfig c;
  c.algorithm = algorithm;
  c.actor_hidden = {16, 16};
  c.critic_hidden = {16, 16};
  c.batch_size = 8;
  c.buffer_capacity = 64;
  c.pid.kp = 0.05;
  c.pid.ki = 0.01;
  c.seed = 3;
  return c;
}

// Feeds n random transitions (drawn from rng) and records an episode cost every 10; a decision step every 10
// transitions, each transition carrying its phase (steps to the next decision step) at s and s'.
inline void feed(PasacAgent& agent, int n, Rng& rng) {
  for (int i = 0; i < n; ++i) {
    std::array<double, 10> s{}, s2{};
    for (int k = 0; k < 10; ++k) {
      s[k] = rng.uniform(0, 20);
      s2[k] = rng.uniform(0, 20);
    }
    const bool allowed = i % 10 == 0;
    const int steps = (10 - i % 10) % 10, next_steps = (10 - (i + 1) % 10) % 10;
    const HybridAction a = agent.act(s, allowed, false, steps);
    Transition t;
    t.state = s;
    t.next_state = s2;
    t.accel_mps2 = a.accel_mps2;
    t.lane_change = a.lane_change;
    t.reward = rng.uniform(-1, 1);
    t.cost = rng.uniform01() < 0.2 ? 1 : 0;
    t.terminated = i % 17 == 16;
    t.lane_change_allowed = allowed;
    t.next_lane_change_allowed = (i + 1) % 10 == 0;
    t.steps_to_decision = steps;
    t.next_steps_to_decision = next_steps;
    agent.observe(t);
    if (i % 10 == 9) agent.record_episode_cost(rng.uniform(0, 5));
  }
}

// A path in this test process's temp folder (removed when the process exits).
inline std::string temp_path(const std::string& name) {
  return (lc::test::process_temp_dir() / ("lc_agent_test_" + name)).string();
}

}  // namespace lc::agent::test
