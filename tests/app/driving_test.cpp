// driving/: the driver's mask, cap and counts on a scripted actor and hand-made step replies, the actors' choices
// without random numbers, and the episode resets (no SUMO).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "driving/driver.hpp"
#include "driving/longitudinal_shield.hpp"
#include "driving/reset_params.hpp"

namespace lc::app {
namespace {

// An actor that proposes a fixed action (masked like a policy) and answers would_change as told, counting calls.
class ScriptedActor final : public Actor {
 public:
  ScriptedActor(double accel_mps2, int lane_change, bool would) : accel_mps2_(accel_mps2), lane_change_(lane_change), would_(would) {}
  agent::HybridAction act(const State&, bool allowed, int steps_to_decision) override {
    last_allowed = allowed;
    last_steps_to_decision = steps_to_decision;
    return {accel_mps2_, allowed ? lane_change_ : 0};
  }
  bool would_change(const State&, int) override {
    ++would_change_calls;
    return would_;
  }
  bool last_allowed = false;       // the mask of the last act call
  int last_steps_to_decision = -1;  // the phase of the last act call
  int would_change_calls = 0;       // would_change calls so far

 private:
  double accel_mps2_;  // proposed acceleration, m/s^2
  int lane_change_;    // proposed lane change where allowed
  bool would_;         // would_change's answer
};

// An observation at episode step `step`: an empty target lane unless the rear gap says otherwise, a leader d_f0_m ahead
// at 5 m/s, the ego at 14 m/s.
StepResult observation(int step, bool bridge_allowed, double d_r1_m = 200.0, double d_f0_m = 200.0) {
  StepResult r;
  r.state = {14, 200, 14, d_r1_m, 5, d_f0_m, 14, 200, 14, 0};
  r.episode_step = step;
  r.lane_change_allowed = bridge_allowed;
  return r;
}

PolicyShields both_shields() {
  PolicyShields s;
  s.lane_change.enabled = true;
  s.longitudinal.enabled = true;
  return s;
}

TEST(PolicyDriver, MasksWithTheBridgeAndTheShieldAndAsksTheActorOnlyWhereTheShieldWithheld) {
  const PolicyDriver driver(both_shields(), 1.0);
  ScriptedActor actor(1.0, 1, true);
  // A decision step with a safe target lane: allowed, the change goes through, nothing masked.
  DrivenAction d = driver.choose(observation(20, true), actor);
  EXPECT_TRUE(d.bridge_allowed);
  EXPECT_TRUE(d.allowed);
  EXPECT_TRUE(actor.last_allowed);
  EXPECT_EQ(d.steps_to_decision, 0);
  EXPECT_EQ(d.sent.lane_change, 1);
  EXPECT_FALSE(d.masked_change);
  EXPECT_EQ(actor.would_change_calls, 0);
  // Rear gap 5 m: the shield withholds the change the actor would make.
  d = driver.choose(observation(30, true, 5.0), actor);
  EXPECT_TRUE(d.bridge_allowed);
  EXPECT_FALSE(d.allowed);
  EXPECT_FALSE(actor.last_allowed);
  EXPECT_EQ(d.sent.lane_change, 0);
  EXPECT_TRUE(d.masked_change);
  EXPECT_EQ(actor.would_change_calls, 1);
  // Not a decision step: nothing offered, nothing masked, no question asked.
  d = driver.choose(observation(33, false, 5.0), actor);
  EXPECT_FALSE(d.allowed);
  EXPECT_FALSE(d.masked_change);
  EXPECT_EQ(d.steps_to_decision, 7);
  EXPECT_EQ(actor.last_steps_to_decision, 7);
  EXPECT_EQ(actor.would_change_calls, 1);
  // Withheld, but the actor would keep its lane: not masked.
  ScriptedActor keeper(1.0, 0, false);
  EXPECT_FALSE(driver.choose(observation(40, true, 5.0), keeper).masked_change);
  EXPECT_EQ(keeper.would_change_calls, 1);
  // Without the lane-change shield the bridge's flag alone decides.
  PolicyShields longitudinal_only = both_shields();
  longitudinal_only.lane_change.enabled = false;
  EXPECT_TRUE(PolicyDriver(longitudinal_only, 1.0).choose(observation(30, true, 5.0), actor).allowed);
}

TEST(PolicyDriver, CapsTheAccelerationAfterTheLagAsTheLongitudinalShield) {
  // Closing on a 5 m/s leader 10 m ahead at 14 m/s: the shield brakes.
  const StepResult obs = observation(1, false, 200.0, 10.0);
  for (const double alpha : {1.0, 0.3}) {
    const PolicyDriver driver(both_shields(), alpha);
    ScriptedActor actor(2.0, 0, false);
    const DrivenAction d = driver.choose(obs, actor);
    EXPECT_EQ(d.proposed.accel_mps2, 2.0);
    EXPECT_EQ(d.sent.accel_mps2, shielded_accel_mps2(obs.state, 2.0, both_shields().longitudinal, alpha));
    EXPECT_LT(d.sent.accel_mps2, 2.0);
    EXPECT_EQ(driver.sent_accel_mps2(obs.state, 2.0), d.sent.accel_mps2);
  }
  // Off: the command itself.
  ScriptedActor actor(2.0, 0, false);
  EXPECT_EQ(PolicyDriver(PolicyShields{}, 1.0).choose(obs, actor).sent.accel_mps2, 2.0);
}

TEST(StepInterventions, CountsCapsRefusalsAndMasksOfAnEpisode) {
  const PolicyDriver driver(both_shields(), 1.0);
  ScriptedActor changer(2.0, 1, true);
  InterventionCounts counts;
  // Step 0: a decision into a safe lane, commanded; SUMO refuses it (lane-change mode 512).
  DrivenAction d = driver.choose(observation(0, true), changer);
  StepResult reply;
  reply.lane_change_commanded = 1;
  reply.lane_change_executed = false;
  StepInterventions s = step_interventions(&d, reply);
  EXPECT_TRUE(s.refused);
  EXPECT_FALSE(s.capped);
  counts.add(s);
  // Step 1: SUMO executes it on its retry (commanded 0, executed): not a refusal.
  d = driver.choose(observation(1, false), changer);
  reply.lane_change_commanded = 0;
  reply.lane_change_executed = true;
  EXPECT_FALSE(step_interventions(&d, reply).refused);
  counts.add(step_interventions(&d, reply));
  // Step 2: capped behind a slow leader 10 m ahead.
  d = driver.choose(observation(2, false, 200.0, 10.0), changer);
  reply = StepResult{};
  s = step_interventions(&d, reply);
  EXPECT_TRUE(s.capped);
  EXPECT_DOUBLE_EQ(s.cut_mps2, 2.0 - d.sent.accel_mps2);
  counts.add(s);
  // Step 10: a decision the shield withholds (rear gap 5 m) and the actor would change: masked, and capped again.
  d = driver.choose(observation(10, true, 5.0, 10.0), changer);
  s = step_interventions(&d, reply);
  EXPECT_TRUE(s.masked);
  counts.add(s);
  EXPECT_EQ(counts.steps, 4);
  EXPECT_EQ(counts.shield_capped_steps, 2);
  EXPECT_EQ(counts.lane_changes_refused, 1);
  EXPECT_EQ(counts.lane_changes_masked, 1);
  EXPECT_DOUBLE_EQ(counts.shield_capped_fraction(), 0.5);
  EXPECT_GT(counts.shield_cut_mean_mps2(), 0.0);
  // A proposal below the cap is not a cut.
  ScriptedActor braker(-9.8, 0, false);
  const DrivenAction braking = driver.choose(observation(3, false, 200.0, 10.0), braker);
  EXPECT_FALSE(step_interventions(&braking, reply).capped);
  // SUMO's driver: no shields; a refusal would still count (the bridge reports none: commanded is 0 for it).
  reply.lane_change_commanded = 1;
  s = step_interventions(nullptr, reply);
  EXPECT_TRUE(s.refused);
  EXPECT_FALSE(s.capped || s.masked);
  // Merging equals counting together.
  InterventionCounts a = counts, b;
  b.add(s);
  a.merge(b);
  EXPECT_EQ(a.steps, 5);
  EXPECT_EQ(a.lane_changes_refused, 2);
  EXPECT_EQ(a.shield_cut_sum_mps2, counts.shield_cut_sum_mps2);
}

// A small learner over the env's state bounds.
std::unique_ptr<agent::PasacAgent> small_learner() {
  agent::PasacConfig c;
  c.actor_hidden = {8, 8};
  c.critic_hidden = {8, 8};
  c.batch_size = 4;
  c.buffer_capacity = 16;
  return std::make_unique<agent::PasacAgent>(c, std::vector<double>{0, 0, 0, 0, 0, 0, 0, 0, 0, -9.8},
                                             std::vector<double>{16.67, 200, 16.67, 200, 16.67, 200, 16.67, 200, 16.67, 5.0});
}

TEST(Actors, WouldChangeDrawsNoRandomNumbers) {
  // The same learner acting with and without would_change calls in between takes the same actions.
  auto with = small_learner(), without = small_learner();
  LearnerActor asked(*with), plain(*without);
  const State s = observation(0, true).state;
  for (const ActMode mode : {ActMode::kRandom, ActMode::kStochastic}) {
    asked.set_mode(mode);
    plain.set_mode(mode);
    for (int k = 0; k < 20; ++k) {
      (void)asked.would_change(s, 0);
      const agent::HybridAction a = asked.act(s, true, 0), b = plain.act(s, true, 0);
      EXPECT_EQ(a.accel_mps2, b.accel_mps2);
      EXPECT_EQ(a.lane_change, b.lane_change);
    }
  }
  // would_change is the deterministic choice with lane changes allowed, for the learner and for its policy.
  agent::Policy policy = with->make_policy();
  agent::Rng rng(3);
  PolicyActor policy_actor(policy, ActMode::kStochastic, rng);
  const agent::Rng::State before = rng.state();
  const bool change = policy.read(s, true).deterministic.lane_change == 1;
  EXPECT_EQ(policy_actor.would_change(s, 0), change);
  EXPECT_EQ(asked.would_change(s, 0), change);
  EXPECT_EQ(rng.state(), before);
  // Deterministic acting draws nothing either; random acting draws a lane change only where allowed.
  policy_actor.set_mode(ActMode::kDeterministic);
  EXPECT_EQ(policy_actor.act(s, true, 0).accel_mps2, policy.read(s, true).deterministic.accel_mps2);
  EXPECT_EQ(rng.state(), before);
  policy_actor.set_mode(ActMode::kRandom);
  agent::Rng copy = rng;
  const agent::HybridAction r = policy_actor.act(s, false, 0);
  EXPECT_EQ(r.accel_mps2, copy.uniform(kAccelMinMps2, kAccelMaxMps2));
  EXPECT_EQ(r.lane_change, 0);
  EXPECT_EQ(rng.state(), copy.state()) << "no lane-change draw where not allowed";
}

TEST(ResetParams, TrainingUsesTheConfigAndEvaluationThePolicy) {
  TrainConfig c = default_config("pasac_pidlag");
  c.env.density_veh_per_km = 20.0;
  c.env.time_limit_s = 60.0;
  c.env.jerk_weight = 0.05;
  c.eval.jerk_weight = 0.01;
  c.env.density_per_lane = false;
  c.env.ego_lane_change_mode = 512;
  c.env.accel_lag_alpha = 0.2;
  const ResetParams t = training_reset_params(c, 1000007);
  EXPECT_EQ(t.seed, 1000007U);
  EXPECT_EQ(t.density_veh_per_km, 20.0);
  EXPECT_FALSE(t.density_per_lane);
  EXPECT_EQ(t.time_limit_s, 60.0);
  EXPECT_EQ(t.ego_driver, EgoDriver::kAgent);
  EXPECT_EQ(t.ego_lane_change_mode, 512);
  EXPECT_EQ(t.accel_lag_alpha, 0.2);
  EXPECT_EQ(t.jerk_weight, 0.05);
  c.env.density_spread_veh_per_km = 5.0;
  const double drawn = training_reset_params(c, 1000007).density_veh_per_km;
  EXPECT_GE(drawn, 15.0);
  EXPECT_LT(drawn, 25.0);
  EXPECT_EQ(training_reset_params(c, 1000007).density_veh_per_km, drawn) << "the same seed, the same density";
  // A policy drives with its own training's mode and lag, whatever the config says; SUMO's driver with the defaults.
  agent::nn::Mlp<float> actor({kStateDim, 4});
  agent::DrivingSettings own;
  own.ego_lane_change_mode = 0;
  own.accel_lag_alpha = 0.5;
  const agent::Policy policy(actor, agent::ObsNormalizer(std::vector<double>(kStateDim, -1.0), std::vector<double>(kStateDim, 1.0), false),
                             agent::HeadConstants{}, own);
  const ResetParams e = policy_reset_params(c, 1000000000003ULL, 18.0, &policy);
  EXPECT_EQ(e.seed, 1000000000003ULL);
  EXPECT_EQ(e.density_veh_per_km, 18.0);
  EXPECT_EQ(e.ego_driver, EgoDriver::kAgent);
  EXPECT_EQ(e.ego_lane_change_mode, 0);
  EXPECT_EQ(e.accel_lag_alpha, 0.5);
  EXPECT_EQ(e.jerk_weight, 0.01);
  const ResetParams sumo = policy_reset_params(c, 1000000000003ULL, 18.0, nullptr);
  EXPECT_EQ(sumo.ego_driver, EgoDriver::kSumo);
  EXPECT_EQ(sumo.ego_lane_change_mode, ResetParams{}.ego_lane_change_mode);
  EXPECT_EQ(sumo.accel_lag_alpha, ResetParams{}.accel_lag_alpha);
  EXPECT_EQ(sumo.jerk_weight, 0.01);
}

}  // namespace
}  // namespace lc::app
