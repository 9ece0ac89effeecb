#include <gtest/gtest.h>

#include "reward.hpp"

namespace lc {
namespace {

TEST(LaneChangeReward, NoLaneChangeIsZero) {
  EXPECT_EQ(lane_change_reward(false, 10.0), 0.0);
  EXPECT_EQ(lane_change_reward(false, 100.0), 0.0);
}

TEST(LaneChangeReward, FrontGapBelowSafeGapCostsFour) {
  EXPECT_EQ(lane_change_reward(true, 24.999), -4.0);
  EXPECT_EQ(lane_change_reward(true, 0.0), -4.0);
}

TEST(LaneChangeReward, FrontGapAtOrAboveSafeGapCostsTwenty) {
  EXPECT_EQ(lane_change_reward(true, 25.0), -20.0);
  EXPECT_EQ(lane_change_reward(true, 200.0), -20.0);
}

TEST(SpeedReward, ZeroWhenFrontGapBelowSafeGap) {
  EXPECT_EQ(speed_reward(15.0, 24.999), 0.0);
  EXPECT_EQ(speed_reward(5.0, 24.999), 0.0);
}

TEST(SpeedReward, AppliesAtFrontGapExactlySafeGap) {
  EXPECT_NEAR(speed_reward(15.0, 25.0), 0.1 * (15.0 - 13.89), 1e-12);
}

TEST(SpeedReward, BandEdgesAreInside) {
  EXPECT_NEAR(speed_reward(13.89, 100.0), 0.0, 1e-12);
  EXPECT_NEAR(speed_reward(16.67, 100.0), 0.1 * (16.67 - 13.89), 1e-12);
  EXPECT_GT(speed_reward(16.67, 100.0), 0.0);
}

TEST(SpeedReward, OutsideBandIsPenalised) {
  EXPECT_NEAR(speed_reward(16.68, 100.0), -0.1 * (16.68 - 13.89), 1e-12);
  EXPECT_NEAR(speed_reward(13.88, 100.0), -0.1 * (13.89 - 13.88), 1e-12);
  EXPECT_NEAR(speed_reward(8.33, 100.0), -0.1 * (13.89 - 8.33), 1e-12);
  EXPECT_NEAR(speed_reward(0.0, 200.0), -1.389, 1e-12);
}

TEST(DistanceReward, ZeroWhenBothGapsAboveSafeGap) {
  EXPECT_EQ(distance_reward(25.001, 25.001), 0.0);
  EXPECT_EQ(distance_reward(200.0, 200.0), 0.0);
}

TEST(DistanceReward, ZeroAtExactlySafeGap) {
  EXPECT_EQ(distance_reward(25.0, 100.0), 0.0);
  EXPECT_EQ(distance_reward(100.0, 25.0), 0.0);
}

TEST(DistanceReward, UsesTheSmallerGap) {
  EXPECT_NEAR(distance_reward(10.0, 100.0), -15.0, 1e-12);
  EXPECT_NEAR(distance_reward(100.0, 5.0), -20.0, 1e-12);
  EXPECT_NEAR(distance_reward(20.0, 5.0), -20.0, 1e-12);
  EXPECT_NEAR(distance_reward(-1.0, 100.0), -26.0, 1e-12);
}

TEST(CollisionReward, MinusTwoHundredOnCollision) {
  EXPECT_EQ(collision_reward(true), -200.0);
  EXPECT_EQ(collision_reward(false), 0.0);
}

TEST(JerkReward, ProportionalToAccelChange) {
  EXPECT_NEAR(jerk_reward(5.0, -9.8), -0.005 * 14.8, 1e-12);
  EXPECT_NEAR(jerk_reward(-1.0, 1.0), -0.01, 1e-12);
  EXPECT_EQ(jerk_reward(2.0, 2.0), 0.0);
}

TEST(JerkReward, ScalesWithTheJerkWeight) {
  EXPECT_EQ(jerk_reward(5.0, -9.8, kJerkWeight), jerk_reward(5.0, -9.8)) << "the default weight is the paper's";
  EXPECT_NEAR(jerk_reward(5.0, -9.8, 0.05), -0.05 * 14.8, 1e-12);
  EXPECT_NEAR(jerk_reward(-1.0, 1.0, 0.05), 10.0 * jerk_reward(-1.0, 1.0), 1e-12);
  EXPECT_EQ(jerk_reward(-1.0, 1.0, 0.0), 0.0);
  EXPECT_EQ(ResetParams{}.jerk_weight, 0.005);

  RewardInputs in;
  in.d_front_m = 200.0;
  in.d_rear_m = 200.0;
  in.v_ego_mps = 15.0;
  in.accel_mps2 = 2.0;
  in.prev_accel_mps2 = -1.0;
  const RewardTerms paper = reward_terms(in);
  EXPECT_NEAR(paper.r_jerk, -0.015, 1e-12);
  in.jerk_weight = 0.05;
  const RewardTerms heavy = reward_terms(in);
  EXPECT_NEAR(heavy.r_jerk, -0.15, 1e-12);
  EXPECT_EQ(heavy.r_spd, paper.r_spd) << "only r_jerk depends on the weight";
  EXPECT_NEAR(heavy.total() - paper.total(), -0.135, 1e-12);
}

TEST(RewardTerms, CombinesAllFiveAndTotalSumsThem) {
  RewardInputs in;
  in.lane_change_decided = true;
  in.lane_change_front_gap_m = 12.0;  // before the step: blocked, cheap change
  in.d_front_m = 30.0;
  in.d_rear_m = 20.0;
  in.v_ego_mps = 15.0;
  in.accel_mps2 = 1.0;
  in.prev_accel_mps2 = -1.0;
  in.collided = true;
  const RewardTerms t = reward_terms(in);
  EXPECT_EQ(t.r_lc, -4.0);
  EXPECT_NEAR(t.r_spd, 0.1 * (15.0 - 13.89), 1e-12);
  EXPECT_NEAR(t.r_dis, -5.0, 1e-12);
  EXPECT_EQ(t.r_collision, -200.0);
  EXPECT_NEAR(t.r_jerk, -0.01, 1e-12);
  EXPECT_NEAR(t.total(), -4.0 + 0.111 - 5.0 - 200.0 - 0.01, 1e-9);
}

TEST(RewardTerms, LaneChangeUsesTheGapBeforeTheStep) {
  RewardInputs in;
  in.lane_change_decided = true;
  in.lane_change_front_gap_m = 40.0;
  in.d_front_m = 10.0;
  in.d_rear_m = 100.0;
  EXPECT_EQ(reward_terms(in).r_lc, -20.0);
}

}  // namespace
}  // namespace lc
