// The evaluation's lane-change shield on hand-made states.
#include <gtest/gtest.h>

#include "lane_change_shield.hpp"

namespace lc::app {
namespace {

std::array<double, kStateDim> state(double d_r1, double v_r1, double d_f1, double v_f1, double v_ego) {
  std::array<double, kStateDim> s{};
  s[kDR1] = d_r1;
  s[kVR1] = v_r1;
  s[kDF1] = d_f1;
  s[kVF1] = v_f1;
  s[kVEgo] = v_ego;
  return s;
}

TEST(LaneChangeShield, AllowsWideSlowGapsAndRefusesCutIns) {
  EXPECT_TRUE(lane_change_is_safe(state(200, 14, 200, 14, 14)));   // empty target lane
  EXPECT_TRUE(lane_change_is_safe(state(30, 16, 30, 12, 14)));     // rear TTC 15 s, front TTC 15 s
  EXPECT_FALSE(lane_change_is_safe(state(5, 14, 100, 14, 14)));    // rear gap under 10 m
  EXPECT_FALSE(lane_change_is_safe(state(-3, 14, 100, 14, 14)));   // a vehicle alongside
  EXPECT_FALSE(lane_change_is_safe(state(20, 12, 100, 14, 2)));    // stopped ego, follower at 12 m/s: TTC 2 s
  EXPECT_TRUE(lane_change_is_safe(state(28, 12, 100, 14, 2)));     // same at 28 m: TTC 2.8 s
  EXPECT_FALSE(lane_change_is_safe(state(100, 14, 8, 14, 14)));    // front gap under 10 m
  EXPECT_FALSE(lane_change_is_safe(state(100, 14, 20, 5, 14)));    // closing on the new leader: TTC 2.2 s
}

}  // namespace
}  // namespace lc::app
