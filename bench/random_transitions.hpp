// Random transitions for the benchmarks that need a filled replay buffer (10-dim state, 10 % decision steps).
#pragma once

#include <array>
#include <cstdint>

#include "pasac_agent.hpp"

namespace lc::bench {

// Adds n random transitions to agent's replay buffer.
inline void fill_random_transitions(agent::PasacAgent& agent, std::int64_t n, agent::Rng& rng) {
  std::array<double, 10> s{}, s2{};  // state and next state, raw units
  for (std::int64_t i = 0; i < n; ++i) {
    for (int k = 0; k < 10; ++k) {
      s[k] = rng.uniform(0, 16);
      s2[k] = rng.uniform(0, 16);
    }
    agent::Transition t;
    t.state = s;
    t.next_state = s2;
    t.accel_mps2 = rng.uniform(-9.8, 5.0);
    t.lane_change = i % 10 == 0 ? static_cast<int>(rng.below(2)) : 0;
    t.reward = rng.uniform(-1, 1);
    t.cost = rng.uniform01() < 0.1 ? 1 : 0;
    t.terminated = false;
    t.lane_change_allowed = i % 10 == 0;
    t.next_lane_change_allowed = i % 10 == 9;
    agent.observe(t);
  }
}

}  // namespace lc::bench
