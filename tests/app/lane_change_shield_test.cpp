// The evaluation's lane-change shield on hand-made states.
#include <gtest/gtest.h>

#include "driving/lane_change_shield.hpp"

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

TEST(LaneChangeShield, LimitsAreTheConfiguredOnes) {
  agent::ShieldSettings wide;
  wide.enabled = true;
  wide.min_gap_m = 40.0;
  wide.min_ttc_s = 6.0;
  EXPECT_TRUE(lane_change_is_safe(state(30, 16, 30, 12, 14)));         // fine for the defaults
  EXPECT_FALSE(lane_change_is_safe(state(30, 16, 30, 12, 14), wide));  // gaps under 40 m
  EXPECT_FALSE(lane_change_is_safe(state(50, 24, 50, 14, 14), wide));  // gaps fine, rear TTC 5 s under 6 s
  EXPECT_TRUE(lane_change_is_safe(state(60, 19, 60, 14, 14), wide));   // rear TTC 12 s, no front closing
}

TEST(LaneChangeShield, MasksOnlyDecisionStepsAndOnlyWhenEnabled) {
  StepResult obs;
  obs.state = state(5, 14, 100, 14, 14);  // unsafe: rear gap 5 m
  agent::ShieldSettings on;
  on.enabled = true;
  const agent::ShieldSettings off;
  obs.lane_change_allowed = true;
  EXPECT_FALSE(shielded_lane_change_allowed(obs, on));
  EXPECT_TRUE(shielded_lane_change_allowed(obs, off));
  obs.state = state(200, 14, 200, 14, 14);  // safe
  EXPECT_TRUE(shielded_lane_change_allowed(obs, on));
  obs.lane_change_allowed = false;  // not a decision step: never allowed
  EXPECT_FALSE(shielded_lane_change_allowed(obs, on));
  EXPECT_FALSE(shielded_lane_change_allowed(obs, off));
}

}  // namespace
}  // namespace lc::app
