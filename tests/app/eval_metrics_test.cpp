// docs/design_choices.md, Evaluation's metrics on tiny hand-made episodes.
#include <gtest/gtest.h>

#include <cmath>

#include "eval_metrics.hpp"

namespace lc {
namespace {

StepResult step(double reward, double accel, double speed, bool lane_change = false, bool collided = false,
                bool end = false) {
  StepResult r;
  r.reward = reward;
  r.accel_executed_mps2 = accel;
  r.ego_speed_mps = speed;
  r.lane_change_executed = lane_change;
  r.collided = collided;
  r.terminated = collided && end;
  r.truncated = !collided && end;
  return r;
}

TEST(EvalAccumulator, MeansOverAllStepsOfAllEpisodes) {
  EvalAccumulator acc(15.0, "x");
  StepResult reset;
  reset.state[kAEgo] = 0.0;
  acc.begin_episode(reset);
  acc.add_step(step(1.0, 1.0, 10.0), 0.0, {});
  acc.add_step(step(-1.0, -1.0, 12.0, true), 0.0, {});
  acc.add_step(step(3.0, 0.0, 14.0, false, false, true), 0.0, {});  // truncated
  acc.begin_episode(reset);
  acc.add_step(step(-203.0, 2.0, 8.0, false, true, true), 0.0, {});  // collision ends it
  const EvalRow row = acc.row();
  EXPECT_EQ(row.episodes, 2);
  EXPECT_EQ(row.steps, 4);
  EXPECT_DOUBLE_EQ(row.avg_reward, (1.0 - 1.0 + 3.0 - 203.0) / 4.0);
  EXPECT_DOUBLE_EQ(row.collision_rate, 0.5);
  EXPECT_DOUBLE_EQ(row.avg_accel_mps2, (1.0 - 1.0 + 0.0 + 2.0) / 4.0);
  EXPECT_DOUBLE_EQ(row.avg_speed_mps, (10.0 + 12.0 + 14.0 + 8.0) / 4.0);
  // |1-0| + |-1-1| + |0-(-1)| per 0.1 s, then the second episode starts from the reset's a = 0: |2-0|.
  EXPECT_NEAR(row.avg_jerk_mps3, (1.0 + 2.0 + 1.0 + 2.0) / 0.1 / 4.0, 1e-9);
  EXPECT_EQ(row.lane_changes, 1);
}

TEST(EvalAccumulator, MergeEqualsOneAccumulator) {
  StepResult reset;
  EvalAccumulator one(10.0, "x"), a(10.0, "x"), b(10.0, "x");
  for (EvalAccumulator* acc : {&one, &a}) {
    acc->begin_episode(reset);
    acc->add_step(step(1.0, 0.5, 9.0, false, false, true), 0.0, {});
  }
  for (EvalAccumulator* acc : {&one, &b}) {
    acc->begin_episode(reset);
    acc->add_step(step(-2.0, -0.5, 11.0, true, true, true), 0.0, {});
  }
  a.merge(b);
  EXPECT_EQ(a.row().episodes, one.row().episodes);
  EXPECT_DOUBLE_EQ(a.row().avg_reward, one.row().avg_reward);
  EXPECT_DOUBLE_EQ(a.row().avg_jerk_mps3, one.row().avg_jerk_mps3);
  EXPECT_DOUBLE_EQ(a.row().collision_rate, 0.5);
  EXPECT_EQ(a.row().lane_changes, 1);
}

TEST(EvalAccumulator, CostsAreMeansPerEpisodeAndInterventionsTotalsOverSteps) {
  EvalAccumulator acc(15.0, "x"), other(15.0, "x");
  StepResult reset;
  acc.begin_episode(reset);
  StepResult risky = step(0.0, 0.0, 10.0);
  risky.cost = 1.0;
  app::StepInterventions capped;
  capped.capped = true;
  capped.cut_mps2 = 2.0;
  acc.add_step(risky, 1.0, capped);
  app::StepInterventions refused;
  refused.refused = true;
  acc.add_step(step(0.0, 0.0, 10.0, false, true, true), 50.0, refused);  // a collision: constraint cost 50
  other.begin_episode(reset);
  app::StepInterventions masked_and_capped = capped;
  masked_and_capped.cut_mps2 = 4.0;
  masked_and_capped.masked = true;
  other.add_step(step(0.0, 0.0, 10.0, false, false, true), 0.0, masked_and_capped);
  acc.merge(other);
  const EvalRow row = acc.row();
  EXPECT_EQ(row.episodes, 2);
  EXPECT_DOUBLE_EQ(row.avg_cost, 1.0 / 2.0);
  EXPECT_DOUBLE_EQ(row.avg_constraint_cost, 51.0 / 2.0);
  EXPECT_DOUBLE_EQ(row.shield_capped_frac, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(row.shield_cut_mean_mps2, 3.0);
  EXPECT_EQ(row.lane_changes_refused, 1);
  EXPECT_EQ(row.lane_changes_masked, 1);
  EXPECT_TRUE(std::isnan(row.cost_limit)) << "set by the evaluator, not accumulated";
  const EvalRow none = EvalAccumulator(15.0, "x").row();
  EXPECT_EQ(none.shield_cut_mean_mps2, 0.0) << "no capped step: 0, not NaN";
  EXPECT_EQ(none.shield_capped_frac, 0.0);
}

}  // namespace
}  // namespace lc
