// The training cost (driving/training_cost.hpp) at the boundaries of its rules, and with every key off.
#include <gtest/gtest.h>

#include <limits>

#include "driving/training_cost.hpp"

namespace lc::app {
namespace {

using State = std::array<double, kStateDim>;  // a raw state, StateIndex order

// A state whose target lane holds a leader d_f1_m ahead at v_f1_mps and a follower d_r1_m behind at v_r1_mps; the ego
// at v_ego_mps.
State target_lane(double d_f1_m, double v_f1_mps, double d_r1_m, double v_r1_mps, double v_ego_mps) {
  State s{};
  s[kDF1] = d_f1_m;
  s[kVF1] = v_f1_mps;
  s[kDR1] = d_r1_m;
  s[kVR1] = v_r1_mps;
  s[kVEgo] = v_ego_mps;
  s[kDF0] = 200.0;
  s[kVF0] = v_ego_mps;
  return s;
}

// A step reply with this TTC cost, executed lane change and collision.
StepResult reply(double ttc_cost, bool changed, bool collided) {
  StepResult r;
  r.cost = ttc_cost;
  r.lane_change_executed = changed;
  r.collided = collided;
  r.terminated = collided;
  return r;
}

CostRules cut_in_rules() {
  CostRules r;
  r.cut_in_cost = true;
  return r;
}

TEST(TargetGapUnsafe, TtcBelowTheThresholdOrAGapAtOrUnderZero) {
  // Leader 27 m ahead, closing at 10 m/s: TTC exactly 2.7 s is not under the threshold; a hair closer is.
  EXPECT_FALSE(target_gap_unsafe(target_lane(27.0, 4.0, 200.0, 14.0, 14.0), 2.7));
  EXPECT_TRUE(target_gap_unsafe(target_lane(26.99, 4.0, 200.0, 14.0, 14.0), 2.7));
  // Follower 27 m behind closing at 10 m/s: the same boundary.
  EXPECT_FALSE(target_gap_unsafe(target_lane(200.0, 14.0, 27.0, 24.0, 14.0), 2.7));
  EXPECT_TRUE(target_gap_unsafe(target_lane(200.0, 14.0, 26.99, 24.0, 14.0), 2.7));
  // Not closing (equal or opening speeds): infinite TTC, however close.
  EXPECT_FALSE(target_gap_unsafe(target_lane(1.0, 14.0, 1.0, 14.0, 14.0), 2.7));
  EXPECT_FALSE(target_gap_unsafe(target_lane(1.0, 20.0, 1.0, 5.0, 14.0), 2.7));
  // A gap exactly 0 (or overlapping) is unsafe whatever the speeds.
  EXPECT_TRUE(target_gap_unsafe(target_lane(0.0, 20.0, 200.0, 14.0, 14.0), 2.7));
  EXPECT_TRUE(target_gap_unsafe(target_lane(200.0, 14.0, 0.0, 5.0, 14.0), 2.7));
  EXPECT_TRUE(target_gap_unsafe(target_lane(200.0, 14.0, -3.0, 5.0, 14.0), 2.7));
  // A missing vehicle reads as 200 m at the ego's speed: safe.
  EXPECT_FALSE(target_gap_unsafe(target_lane(200.0, 14.0, 200.0, 14.0, 14.0), 2.7));
  // The threshold is the given one (the env spec's).
  EXPECT_TRUE(target_gap_unsafe(target_lane(27.0, 4.0, 200.0, 14.0, 14.0), 3.0));
  EXPECT_EQ(gap_ttc_s(10.0, 0.0), std::numeric_limits<double>::infinity());
  EXPECT_EQ(gap_ttc_s(10.0, 4.0), 2.5);
}

TEST(TrainingStepCost, CutInCostsAtLeastOneOnTheStepTheChangeIsExecuted) {
  const State unsafe = target_lane(10.0, 4.0, 200.0, 14.0, 14.0);  // TTC 1 s to the new leader
  const State safe = target_lane(200.0, 14.0, 200.0, 14.0, 14.0);
  EXPECT_EQ(training_step_cost(cut_in_rules(), unsafe, reply(0.0, true, false)), 1.0);
  EXPECT_EQ(training_step_cost(cut_in_rules(), unsafe, reply(1.0, true, false)), 1.0) << "at least 1, not 2";
  EXPECT_EQ(training_step_cost(cut_in_rules(), unsafe, reply(0.0, false, false)), 0.0) << "no change executed";
  EXPECT_EQ(training_step_cost(cut_in_rules(), safe, reply(0.0, true, false)), 0.0) << "a safe change";
  EXPECT_EQ(training_step_cost(CostRules{}, unsafe, reply(0.0, true, false)), 0.0) << "the key off";
  // Exactly at the threshold: not a cut-in.
  EXPECT_EQ(training_step_cost(cut_in_rules(), target_lane(27.0, 4.0, 200.0, 14.0, 14.0), reply(0.0, true, false)), 0.0);
  // A gap exactly 0 with no closing speed is one.
  EXPECT_EQ(training_step_cost(cut_in_rules(), target_lane(200.0, 14.0, 0.0, 14.0, 14.0), reply(0.0, true, false)), 1.0);
}

TEST(TrainingStepCost, ACollisionCostsAtLeastTheLimitWhenItViolatesIt) {
  const State s = target_lane(200.0, 14.0, 200.0, 14.0, 14.0);
  CostRules r;
  r.collision_cost = 5.0;
  r.cost_limit = 25.0;
  EXPECT_EQ(training_step_cost(r, s, reply(0.0, false, true)), 5.0) << "the key off: the collision cost only";
  r.collision_violates_limit = true;
  EXPECT_EQ(training_step_cost(r, s, reply(0.0, false, true)), 25.0) << "raised to d";
  EXPECT_EQ(training_step_cost(r, s, reply(1.0, false, false)), 1.0) << "no collision: untouched";
  r.collision_cost = 40.0;
  EXPECT_EQ(training_step_cost(r, s, reply(1.0, false, true)), 41.0) << "already above d";
  // d = 0 (the paper's limit): max(TTC cost + collision cost, 0), so the key changes nothing.
  r.cost_limit = 0.0;
  r.collision_cost = 0.0;
  EXPECT_EQ(training_step_cost(r, s, reply(0.0, false, true)), 0.0);
  r.collision_cost = 3.0;
  EXPECT_EQ(training_step_cost(r, s, reply(0.0, false, true)), 3.0);
  // All three rules on one step: TTC 0, raised to 1 by the cut-in, plus 2, raised to d = 10.
  CostRules all = cut_in_rules();
  all.collision_cost = 2.0;
  all.collision_violates_limit = true;
  all.cost_limit = 10.0;
  const State unsafe = target_lane(10.0, 4.0, 200.0, 14.0, 14.0);
  EXPECT_EQ(training_step_cost(all, unsafe, reply(0.0, true, true)), 10.0);
  all.cost_limit = 2.5;
  EXPECT_EQ(training_step_cost(all, unsafe, reply(0.0, true, true)), 3.0) << "1 + 2 is above d";
}

TEST(TrainingStepCost, EveryKeyOffIsTheTtcCostPlusTheCollisionCost) {
  TrainConfig c = default_config("pasac_pidlag");
  c.env.collision_cost = 7.5;
  c.agent.pid.cost_limit = 25.0;
  const CostRules r = cost_rules(c, 2.7);
  EXPECT_FALSE(r.cut_in_cost);
  EXPECT_FALSE(r.collision_violates_limit);
  const State unsafe = target_lane(0.0, 4.0, 0.0, 24.0, 14.0);
  for (const double ttc_cost : {0.0, 1.0})
    for (const bool changed : {false, true})
      for (const bool collided : {false, true})
        EXPECT_EQ(training_step_cost(r, unsafe, reply(ttc_cost, changed, collided)),
                  ttc_cost + (collided ? 7.5 : 0.0));
  c.env.cut_in_cost = true;
  c.env.collision_violates_limit = true;
  const CostRules on = cost_rules(c, 3.0);
  EXPECT_TRUE(on.cut_in_cost && on.collision_violates_limit);
  EXPECT_EQ(on.cost_limit, 25.0);
  EXPECT_EQ(on.ttc_threshold_s, 3.0);
}

}  // namespace
}  // namespace lc::app
