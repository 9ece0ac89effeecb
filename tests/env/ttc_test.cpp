#include <gtest/gtest.h>

#include <cmath>

#include "ttc.hpp"

namespace lc {
namespace {

TEST(Ttc, GapOverClosingSpeed) {
  EXPECT_NEAR(time_to_collision(20.0, 4.0), 5.0, 1e-12);
  EXPECT_NEAR(leader_ttc(20.0, 14.0, 10.0), 5.0, 1e-12);
  EXPECT_NEAR(follower_ttc(20.0, 14.0, 10.0), 5.0, 1e-12);
}

TEST(Ttc, InfiniteWhenNotClosing) {
  EXPECT_TRUE(std::isinf(leader_ttc(20.0, 10.0, 10.0)));
  EXPECT_TRUE(std::isinf(leader_ttc(20.0, 10.0, 12.0)));
  EXPECT_TRUE(std::isinf(follower_ttc(20.0, 10.0, 10.0)));
  EXPECT_TRUE(std::isinf(follower_ttc(20.0, 9.0, 10.0)));
}

TEST(Ttc, FollowerClosingUsesFollowerMinusEgo) {
  // Ego at 8 m/s, follower at 12 m/s, 8 m behind: 2 s.
  EXPECT_NEAR(follower_ttc(8.0, 12.0, 8.0), 2.0, 1e-12);
  // The same speeds seen as a leader are not closing.
  EXPECT_TRUE(std::isinf(leader_ttc(8.0, 8.0, 12.0)));
}

TEST(Ttc, ZeroOnceTouching) {
  EXPECT_EQ(time_to_collision(0.0, 3.0), 0.0);
  EXPECT_EQ(time_to_collision(-0.5, 3.0), 0.0);
}

TEST(Ttc, NoLeaderReadsAsEgoSpeedAndIsInfinite) {
  // The missing-vehicle rule gives speed = ego speed: no closing.
  EXPECT_TRUE(std::isinf(leader_ttc(200.0, 15.0, 15.0)));
}

TEST(TtcCost, OneStrictlyBetweenZeroAndThreshold) {
  const double inf = kNoCollisionTtcS;
  EXPECT_EQ(ttc_cost(2.69, inf), 1.0);
  EXPECT_EQ(ttc_cost(inf, 2.69), 1.0);
  EXPECT_EQ(ttc_cost(0.01, inf), 1.0);
  EXPECT_EQ(ttc_cost(2.7, inf), 0.0);
  EXPECT_EQ(ttc_cost(inf, 2.7), 0.0);
  EXPECT_EQ(ttc_cost(0.0, inf), 0.0);
  EXPECT_EQ(ttc_cost(inf, inf), 0.0);
  EXPECT_EQ(ttc_cost(5.0, 1.0), 1.0);
}

TEST(TtcCost, ThresholdIsPaperValue) { EXPECT_EQ(kTtcThresholdS, 2.7); }

}  // namespace
}  // namespace lc
