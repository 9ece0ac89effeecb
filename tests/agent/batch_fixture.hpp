// Small configurations and random minibatches for the learner tests.
#pragma once

#include "pasac_learner.hpp"
#include "rng.hpp"

namespace lc::agent::test {

// A small config: 10-dim state, narrow nets, a narrow log-std clamp so some samples hit it.
inline PasacConfig small_config(Algorithm algorithm, bool critic_action_scaled) {
  PasacConfig c;
  c.algorithm = algorithm;
  c.actor_hidden = {6, 5};
  c.critic_hidden = {7, 5};
  c.batch_size = 9;
  c.buffer_capacity = 100;
  c.log_std_min = -0.4;
  c.log_std_max = 0.25;
  c.critic_action_scaled = critic_action_scaled;
  c.gamma = 0.9;
  c.seed = 7;
  return c;
}

// A random batch with mixed masks, terminal flags and actions.
template <class T>
Batch<T> random_batch(int state_dim, int n, Rng& rng) {
  Batch<T> b;
  b.resize(state_dim, n);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < state_dim; ++i) {
      b.state(i, j) = static_cast<T>(rng.normal_pair()[0]);
      b.next_state(i, j) = static_cast<T>(rng.normal_pair()[0]);
    }
    b.accel(j) = static_cast<T>(rng.uniform(-9.8, 5.0));
    b.lane_change(j) = static_cast<int>(rng.below(2));
    b.reward(j) = static_cast<T>(rng.normal_pair()[0]);
    b.cost(j) = rng.uniform01() < 0.3 ? T(1) : T(0);
    b.terminated(j) = (j % 3 == 1) ? T(1) : T(0);
    b.allowed(j) = (j % 2 == 0) ? T(1) : T(0);
    b.next_allowed(j) = (j % 4 < 2) ? T(1) : T(0);
  }
  return b;
}

// Standard normal noise row.
template <class T>
nn::RowArray<T> noise_row(int n, Rng& rng) {
  nn::RowArray<T> row(n);
  rng.fill_normal(row.data(), n);
  return row;
}

}  // namespace lc::agent::test
