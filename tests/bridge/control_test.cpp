// The ego obeys commanded accelerations and lane changes as docs/design_choices.md, Environment says.
#include <libsumo/libtraci.h>

#include "sumo_env_fixture.hpp"

namespace lc::test {
namespace {

class ControlTest : public SumoEnvTest {};

TEST_F(ControlTest, SpeedChangesByAccelTimesStepUntilZero) {
  start();
  StepResult r = env->reset(params(3, 0.0));
  // Accelerate well past the speed limit, then brake hard down to a stop.
  std::vector<double> accels(30, 5.0);
  for (double a : {-1.0, 0.0, 2.5, -3.3}) accels.push_back(a);
  for (int k = 0; k < 40; ++k) accels.push_back(-9.8);
  double v = r.ego_speed_mps;
  int steps_at_zero = 0;
  for (double a : accels) {
    r = env->step(Action{a, kKeepLane});
    const double sumo_v = libtraci::Vehicle::getSpeed("ego");
    EXPECT_NEAR(r.ego_speed_mps, sumo_v, 1e-12);
    if (v + a * 0.1 > 0.0) {
      EXPECT_NEAR(sumo_v - v, a * 0.1, 1e-6) << "from " << v << " with a=" << a;
      EXPECT_NEAR(r.accel_executed_mps2, a, 1e-6);
    } else {
      EXPECT_NEAR(sumo_v, 0.0, 1e-9);
      ++steps_at_zero;
    }
    EXPECT_EQ(r.accel_commanded_mps2, a);
    v = sumo_v;
    ASSERT_FALSE(r.terminated || r.truncated) << "at t=" << r.sim_time_s;
  }
  EXPECT_GT(v + 0.0, -1e-12);
  EXPECT_GT(steps_at_zero, 5);
}

TEST_F(ControlTest, AccelIsClippedToTheLimits) {
  start();
  StepResult r = env->reset(params(3, 0.0));
  double v = r.ego_speed_mps;
  r = env->step(Action{12.0, kKeepLane});
  EXPECT_NEAR(r.ego_speed_mps - v, 0.5, 1e-6);
  EXPECT_EQ(r.accel_commanded_mps2, 12.0);
  v = r.ego_speed_mps;
  r = env->step(Action{-30.0, kKeepLane});
  EXPECT_NEAR(r.ego_speed_mps - v, -0.98, 1e-6);
}

TEST_F(ControlTest, LaneChangeOnlyOnDecisionStepsAndExecutedWithinThePeriod) {
  start();
  StepResult r = env->reset(params(4, 0.0));
  EXPECT_TRUE(r.lane_change_allowed);
  int lane = r.ego_lane;
  for (int k = 0; k < 25; ++k) {
    const bool decision = k % 10 == 0;
    r = env->step(Action{0.0, kChangeLane});
    EXPECT_EQ(r.lane_change_allowed, (k + 1) % 10 == 0) << "after step " << k + 1;
    EXPECT_EQ(r.lane_change_commanded, decision ? 1 : 0) << k;
    EXPECT_EQ(r.lane_change_executed, decision) << k;  // non-sublane changes complete in the step
    EXPECT_EQ(r.ego_lane != lane, decision) << k;
    EXPECT_EQ(r.ego_lane, libtraci::Vehicle::getLaneIndex("ego"));
    EXPECT_EQ(r.terms.r_lc, decision ? -20.0 : 0.0) << k;  // empty road: d_F0 = 200 >= 25
    lane = r.ego_lane;
  }
}

TEST_F(ControlTest, LaneChangeIntoAnOccupiedSlotIsACollision) {
  start();
  StepResult r = env->reset(params(4, 0.0));
  const int other = r.ego_lane == 0 ? 1 : 0;
  // A vehicle alongside the ego on the other lane, held at the ego's speed.
  libtraci::Vehicle::add("side", "main", "traffic", "now", std::to_string(other), std::to_string(r.ego_pos_m + 3.0),
                         std::to_string(r.ego_speed_mps));
  r = env->step(Action{0.0, kKeepLane});
  libtraci::Vehicle::setSpeedMode("side", 0);
  libtraci::Vehicle::setLaneChangeMode("side", 0);
  while (r.episode_step < 10) {
    libtraci::Vehicle::setSpeed("side", r.ego_speed_mps);
    r = env->step(Action{0.0, kKeepLane});
    ASSERT_FALSE(r.terminated);
  }
  EXPECT_LT(r.state[kDF1], 0.0);  // overlapping side by side: negative gap on the other lane
  ASSERT_TRUE(r.lane_change_allowed);
  libtraci::Vehicle::setSpeed("side", r.ego_speed_mps);
  r = env->step(Action{0.0, kChangeLane});
  EXPECT_TRUE(r.lane_change_executed);
  EXPECT_TRUE(r.collided);
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.terms.r_collision, -200.0);
}

TEST_F(ControlTest, KeepOnDecisionStepsDoesNotChangeLane) {
  start();
  StepResult r = env->reset(params(4, 15.0));
  const int lane = r.ego_lane;
  for (int k = 0; k < 30; ++k) {
    r = env->step(Action{0.0, kKeepLane});
    EXPECT_EQ(r.ego_lane, lane);
    EXPECT_FALSE(r.lane_change_executed);
    EXPECT_EQ(r.terms.r_lc, 0.0);
  }
}

TEST_F(ControlTest, SumoDriverIgnoresActionsAndReportsWhatItDid) {
  start();
  StepResult r = env->reset(params(6, 15.0, EgoDriver::kSumo));
  double v = r.ego_speed_mps;
  for (int k = 0; k < 60; ++k) {
    r = env->step(Action{-9.8, kChangeLane});
    EXPECT_EQ(r.lane_change_commanded, 0);
    EXPECT_NEAR(r.accel_executed_mps2, (r.ego_speed_mps - v) / 0.1, 1e-6);
    if (r.lane_change_executed) EXPECT_EQ(r.terms.r_lc, r.terms.r_lc < -10 ? -20.0 : -4.0);
    else EXPECT_EQ(r.terms.r_lc, 0.0);
    v = r.ego_speed_mps;
    ASSERT_FALSE(r.terminated);
  }
  EXPECT_GT(v, 8.33);  // SUMO's driver sped up although -9.8 was asked for every step
}

}  // namespace
}  // namespace lc::test
