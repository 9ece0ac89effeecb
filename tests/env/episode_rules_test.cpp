#include <gtest/gtest.h>

#include "episode_rules.hpp"

namespace lc {
namespace {

TEST(DecisionStep, EveryTenthStepFromZero) {
  EXPECT_TRUE(is_decision_step(0));
  for (int k = 1; k < 10; ++k) EXPECT_FALSE(is_decision_step(k)) << k;
  EXPECT_TRUE(is_decision_step(10));
  EXPECT_TRUE(is_decision_step(20));
  EXPECT_FALSE(is_decision_step(21));
}

TEST(ClipAccel, ToPaperLimits) {
  EXPECT_EQ(clip_accel(-20.0), -9.8);
  EXPECT_EQ(clip_accel(7.0), 5.0);
  EXPECT_EQ(clip_accel(1.25), 1.25);
  EXPECT_EQ(clip_accel(-9.8), -9.8);
}

TEST(CommandedSpeed, NeverBelowZero) {
  EXPECT_NEAR(commanded_speed(10.0, 2.0), 10.2, 1e-12);
  EXPECT_EQ(commanded_speed(0.5, -9.8), 0.0);
}

TEST(EpisodeEnd, RoadEndAndTimeLimit) {
  EXPECT_FALSE(reached_road_end(989.9, 1000.0, 10.0));
  EXPECT_TRUE(reached_road_end(990.0, 1000.0, 10.0));
  EXPECT_FALSE(reached_time_limit(199.8, 200.0));
  EXPECT_TRUE(reached_time_limit(200.0 - 1e-12, 200.0));
}

}  // namespace
}  // namespace lc
