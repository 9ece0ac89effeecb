// The state against independent TraCI queries at the same step (libtraci's open connection).
#include <libsumo/libtraci.h>

#include <cmath>

#include "sumo_env_fixture.hpp"

namespace lc::test {
namespace {

constexpr double kMissingGap = 200.0;

// Gap and speed of one neighbour as SUMO's own queries give them, with the missing-vehicle rule.
struct Expected {
  double gap_m;      // bumper-to-bumper gap, m
  double speed_mps;  // its speed, m/s
};

Expected with_rule(const std::string& id, double gap, double v_ego) {
  if (id.empty() || gap > kMissingGap) return {kMissingGap, v_ego};
  return {gap, libtraci::Vehicle::getSpeed(id)};
}

// Leader / follower on the ego's lane from getLeader / getFollower.
Expected expected_own(bool ahead, double v_ego) {
  if (ahead) {
    const auto [id, d] = libtraci::Vehicle::getLeader("ego", kMissingGap);
    return with_rule(id, id.empty() ? 0.0 : d + libtraci::Vehicle::getMinGap("ego"), v_ego);
  }
  const auto [id, d] = libtraci::Vehicle::getFollower("ego", kMissingGap);
  return with_rule(id, id.empty() ? 0.0 : d + libtraci::Vehicle::getMinGap(id), v_ego);
}

// Leader / follower on the other lane from every vehicle's individually queried lane and position.
Expected expected_other(bool ahead, double v_ego) {
  const int lane = libtraci::Vehicle::getLaneIndex("ego");
  const int other = lane == 0 ? 1 : 0;
  const double ego_pos = libtraci::Vehicle::getLanePosition("ego");
  const double ego_len = libtraci::Vehicle::getLength("ego");
  std::string best;
  double best_gap = 0.0;
  for (const std::string& id : libtraci::Vehicle::getIDList()) {
    if (id == "ego" || libtraci::Vehicle::getLaneIndex(id) != other) continue;
    const double pos = libtraci::Vehicle::getLanePosition(id);
    if ((pos >= ego_pos) != ahead) continue;
    const double gap = ahead ? pos - libtraci::Vehicle::getLength(id) - ego_pos : ego_pos - ego_len - pos;
    if (best.empty() || gap < best_gap) best = id, best_gap = gap;
  }
  return with_rule(best, best_gap, v_ego);
}

void expect_state_matches_sumo(const StepResult& r, const std::string& where) {
  const double v_ego = libtraci::Vehicle::getSpeed("ego");
  ASSERT_EQ(r.ego_lane, libtraci::Vehicle::getLaneIndex("ego")) << where;
  EXPECT_NEAR(r.ego_pos_m, libtraci::Vehicle::getLanePosition("ego"), 1e-9) << where;
  EXPECT_NEAR(r.state[kVEgo], v_ego, 1e-9) << where;
  const std::pair<int, Expected> expected[] = {{kDF1, expected_other(true, v_ego)},
                                               {kDR1, expected_other(false, v_ego)},
                                               {kDF0, expected_own(true, v_ego)},
                                               {kDR0, expected_own(false, v_ego)}};
  for (const auto& [gap_index, e] : expected) {
    EXPECT_NEAR(r.state[gap_index], e.gap_m, 1e-6) << where << " " << kStateNames[gap_index];
    EXPECT_NEAR(r.state[gap_index - 1], e.speed_mps, 1e-9) << where << " " << kStateNames[gap_index - 1];
  }
}

class StateTest : public SumoEnvTest {};

TEST_F(StateTest, MatchesSumoQueriesOnBothLanesIncludingRightAfterLaneChanges) {
  start();
  StepResult r = env->reset(params(5, 15.0));
  expect_state_matches_sumo(r, "after reset");
  int lane_changes = 0;
  int present_other = 0;
  for (int k = 0; k < 80 && !r.terminated && !r.truncated; ++k) {
    Action a;
    a.accel_mps2 = (k % 20 < 10) ? 1.0 : -0.5;
    a.lane_change = (k % 20 == 0) ? kChangeLane : kKeepLane;
    r = env->step(a);
    if (r.lane_change_executed) ++lane_changes;
    if (r.state[kDF1] < kMissingGap || r.state[kDR1] < kMissingGap) ++present_other;
    expect_state_matches_sumo(r, "step " + std::to_string(r.episode_step) +
                                     (r.lane_change_executed ? " (just changed lane)" : ""));
    if (HasFatalFailure()) return;
  }
  EXPECT_GE(lane_changes, 2);
  EXPECT_GT(present_other, 0);
}

TEST_F(StateTest, EmptyRoadReadsAsMissingVehicles) {
  start();
  StepResult r = env->reset(params(1, 0.0));
  for (int k = 0; k < 3; ++k) r = env->step(Action{0.5, kKeepLane});
  for (int gap : {kDF1, kDR1, kDF0, kDR0}) {
    EXPECT_EQ(r.state[gap], kMissingGap) << kStateNames[gap];
    EXPECT_EQ(r.state[gap - 1], r.state[kVEgo]) << kStateNames[gap - 1];
  }
  EXPECT_TRUE(std::isinf(r.ttc_leader_s));
  EXPECT_TRUE(std::isinf(r.ttc_follower_s));
  EXPECT_EQ(r.cost, 0.0);
  expect_state_matches_sumo(r, "empty road");
}

TEST_F(StateTest, AccelerationEntryIsTheExecutedAcceleration) {
  start();
  StepResult r = env->reset(params(2, 10.0));
  EXPECT_EQ(r.state[kAEgo], 0.0);
  r = env->step(Action{2.0, kKeepLane});
  EXPECT_NEAR(r.state[kAEgo], 2.0, 1e-6);
  EXPECT_NEAR(r.state[kAEgo], libtraci::Vehicle::getAcceleration("ego"), 1e-12);
  EXPECT_NEAR(r.accel_executed_mps2, 2.0, 1e-6);
}

}  // namespace
}  // namespace lc::test
