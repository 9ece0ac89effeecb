// Replay buffer: wraparound, seeded uniform sampling, gathering with scaling, bad input.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>

#include "replay_buffer.hpp"

namespace lc::agent {
namespace {

std::array<double, 3> state_of(double x) { return {x, 2 * x, -x}; }

Transition transition(const std::array<double, 3>& s, const std::array<double, 3>& s2, double reward) {
  Transition t;
  t.state = s;
  t.next_state = s2;
  t.accel_mps2 = reward / 10;
  t.lane_change = static_cast<int>(reward) % 2;
  t.reward = reward;
  t.cost = reward > 3 ? 1 : 0;
  t.terminated = static_cast<int>(reward) % 3 == 0;
  t.lane_change_allowed = true;
  t.next_lane_change_allowed = false;
  return t;
}

TEST(ReplayBuffer, WrapsAroundOverwritingTheOldest) {
  ReplayBuffer buffer(5, 3, 1);
  for (int i = 0; i < 7; ++i) {
    const auto s = state_of(i), s2 = state_of(i + 1);
    buffer.add(transition(s, s2, i));
  }
  EXPECT_EQ(buffer.size(), 5);
  EXPECT_EQ(buffer.next_index(), 2);
  EXPECT_EQ(buffer.total_added(), 7u);
  const float expected[5] = {5, 6, 2, 3, 4};
  for (int slot = 0; slot < 5; ++slot) {
    EXPECT_EQ(buffer.reward_at(slot), expected[slot]);
    EXPECT_EQ(buffer.state_at(slot)[1], 2 * expected[slot]);
  }
}

TEST(ReplayBuffer, SamplingIsSeededUniformAndWithinSize) {
  ReplayBuffer a(100, 3, 9), b(100, 3, 9), c(100, 3, 10);
  for (int i = 0; i < 40; ++i) {
    const auto s = state_of(i);
    for (auto* buf : {&a, &b, &c}) buf->add(transition(s, s, i));
  }
  std::vector<std::int64_t> ia, ib, ic;
  a.sample_indices(64, ia);
  b.sample_indices(64, ib);
  c.sample_indices(64, ic);
  EXPECT_EQ(ia, ib);
  EXPECT_NE(ia, ic);
  std::vector<int> counts(40, 0);
  const int draws = 400;
  for (int k = 0; k < draws; ++k) {
    a.sample_indices(100, ia);
    for (auto i : ia) {
      ASSERT_GE(i, 0);
      ASSERT_LT(i, 40);
      ++counts[static_cast<std::size_t>(i)];
    }
  }
  // Chi-square with 39 degrees of freedom: 99.99th percentile is about 80.
  const double expected = draws * 100.0 / 40;
  double chi2 = 0;
  for (int n : counts) chi2 += (n - expected) * (n - expected) / expected;
  EXPECT_LT(chi2, 80.0);
}

TEST(ReplayBuffer, GatherScalesStatesAndCopiesFields) {
  ReplayBuffer buffer(10, 3, 1);
  const auto s = state_of(1), s2 = state_of(2);
  buffer.add(transition(s, s2, 4));
  ObsNormalizer scale({0, 0, -4}, {4, 4, 0}, true);
  Batch<float> batch;
  buffer.gather({0, 0}, scale, batch);
  ASSERT_EQ(batch.size(), 2);
  EXPECT_FLOAT_EQ(batch.state(0, 1), -0.5f);      // (1 - 2) / 2
  EXPECT_FLOAT_EQ(batch.state(1, 1), 0.0f);       // (2 - 2) / 2
  EXPECT_FLOAT_EQ(batch.next_state(2, 0), 0.0f);  // (-2 + 2) / 2
  EXPECT_FLOAT_EQ(batch.reward(0), 4.0f);
  EXPECT_FLOAT_EQ(batch.cost(0), 1.0f);
  EXPECT_FLOAT_EQ(batch.accel(0), 0.4f);
  EXPECT_EQ(batch.lane_change(0), 0);
  EXPECT_EQ(batch.terminated(0), 0.0f);
  EXPECT_EQ(batch.allowed(0), 1.0f);
  EXPECT_EQ(batch.next_allowed(0), 0.0f);
}

TEST(ReplayBuffer, RejectsBadTransitionsAndReportsMemory) {
  ReplayBuffer buffer(1000, 3, 1);
  const auto s = state_of(1);
  auto bad = s;
  bad[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(buffer.add(transition(bad, s, 1)), std::invalid_argument);
  EXPECT_THROW(buffer.add(transition(s, bad, 1)), std::invalid_argument);
  auto t = transition(s, s, 1);
  t.lane_change = 2;
  EXPECT_THROW(buffer.add(t), std::invalid_argument);
  const std::array<double, 2> short_state{1, 2};
  t = transition(s, s, 1);
  t.state = short_state;
  EXPECT_THROW(buffer.add(t), std::invalid_argument);
  EXPECT_EQ(buffer.size(), 0);
  std::vector<std::int64_t> idx;
  EXPECT_THROW(buffer.sample_indices(4, idx), std::logic_error);
  EXPECT_EQ(buffer.memory_bytes(), 1000u * ((2 * 3 + 3) * 4 + 4));
}

}  // namespace
}  // namespace lc::agent
