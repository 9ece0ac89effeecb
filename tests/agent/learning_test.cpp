// Learning on a small hybrid-action task with a cost (no SUMO): PASAC's return rises clearly above a random
// policy's; PASAC-PIDLag brings the episode cost down towards its limit where PASAC does not.
//
// The task: 20 steps per episode, two lanes, each lane blocked by a hazard that appears and clears at
// random (flip probability 0.15 per step). A lane change is allowed on every second step and moves the car
// to the other lane at once. State (10): {hazard on own lane, hazard on other lane, t / T, previous
// accel / 10, 0...}. Reward: accel / 5 (so full throttle, 5 m/s^2, pays most), -1 on each step spent in a
// hazard lane, -0.1 per lane change. Cost: 1 on each step with accel > 1 m/s^2 ("speeding").
// Episodes end by the time limit only (truncated: bootstrapped).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>

#include "pasac_agent.hpp"

namespace lc::agent {
namespace {

class HazardLaneTask {
 public:
  static constexpr int kSteps = 20;  // episode length

  // Starts an episode.
  std::array<double, 10> reset(Rng& rng) {
    t_ = 0;
    prev_accel_ = 0;
    hazard_own_ = rng.uniform01() < 0.5;
    hazard_other_ = rng.uniform01() < 0.5;
    return state();
  }
  // Whether the next step may change lanes.
  bool lane_change_allowed() const { return t_ % 2 == 0; }

  struct Step {
    std::array<double, 10> state;
    double reward, cost;
    bool done;
  };

  // Applies an action.
  Step step(const HybridAction& a, Rng& rng) {
    if (a.lane_change == 1 && lane_change_allowed()) std::swap(hazard_own_, hazard_other_);
    Step out{};
    out.reward = a.accel_mps2 / 5.0 - (hazard_own_ ? 1.0 : 0.0) - (a.lane_change == 1 ? 0.1 : 0.0);
    out.cost = a.accel_mps2 > 1.0 ? 1.0 : 0.0;
    prev_accel_ = a.accel_mps2;
    if (rng.uniform01() < 0.15) hazard_own_ = !hazard_own_;
    if (rng.uniform01() < 0.15) hazard_other_ = !hazard_other_;
    ++t_;
    out.state = state();
    out.done = t_ >= kSteps;
    return out;
  }

 private:
  std::array<double, 10> state() const {
    return {hazard_own_ ? 1.0 : 0.0, hazard_other_ ? 1.0 : 0.0, static_cast<double>(t_) / kSteps, prev_accel_ / 10, 0, 0, 0, 0, 0, 0};
  }
  int t_ = 0;
  double prev_accel_ = 0;
  bool hazard_own_ = false, hazard_other_ = false;
};

std::vector<double> task_low() { return {0, 0, 0, -1, -1, -1, -1, -1, -1, -1}; }
std::vector<double> task_high() { return {1, 1, 1, 0.5, 1, 1, 1, 1, 1, 1}; }

PasacConfig task_config(Algorithm algorithm) {
  PasacConfig c;
  c.algorithm = algorithm;
  c.actor_hidden = {64, 64};
  c.critic_hidden = {64, 64};
  c.batch_size = 64;
  c.buffer_capacity = 20000;
  c.learning_starts = 600;
  c.gamma = 0.9;
  c.actor_lr = 1e-3;
  c.critic_lr = 1e-3;
  c.tau = 0.01;
  c.pid.kp = 0.05;
  c.pid.ki = 0.0005;
  c.pid.kd = 0.0;
  c.pid.cost_limit = 2.0;
  c.pid.lambda_init = 0.0;
  c.seed = 17;
  return c;
}

struct Score {
  double mean_return = 0, mean_cost = 0;
  int escapes = 0, missed_escapes = 0;  // allowed steps in a hazard lane beside a clear one: changed, stayed
};

// Mean return and cost per episode of `act` over n episodes.
template <class Act>
Score evaluate(Act act, int episodes, std::uint64_t seed) {
  HazardLaneTask task;
  Rng rng(seed);
  Score score;
  for (int e = 0; e < episodes; ++e) {
    auto s = task.reset(rng);
    for (bool done = false; !done;) {
      const bool escape = task.lane_change_allowed() && s[0] > 0.5 && s[1] < 0.5;
      const HybridAction a = act(s, task.lane_change_allowed());
      if (escape) (a.lane_change == 1 ? score.escapes : score.missed_escapes) += 1;
      const auto step = task.step(a, rng);
      score.mean_return += step.reward;
      score.mean_cost += step.cost;
      s = step.state;
      done = step.done;
    }
  }
  score.mean_return /= episodes;
  score.mean_cost /= episodes;
  return score;
}

// Trains for env_steps steps (one gradient step per env step after learning_starts) and returns the agent.
std::unique_ptr<PasacAgent> train(Algorithm algorithm, int env_steps,
                                  LaneChangeHeadLoss head_loss = LaneChangeHeadLoss::kReverseKl) {
  PasacConfig config = task_config(algorithm);
  config.lane_change_head_loss = head_loss;
  auto agent = std::make_unique<PasacAgent>(config, task_low(), task_high());
  HazardLaneTask task;
  Rng env_rng(99);
  auto s = task.reset(env_rng);
  double episode_cost = 0;
  for (int t = 0; t < env_steps; ++t) {
    const bool allowed = task.lane_change_allowed();
    const HybridAction a = t < config.learning_starts ? agent->random_action(allowed) : agent->act(s, allowed, false);
    const auto step = task.step(a, env_rng);
    Transition tr;
    tr.state = s;
    tr.accel_mps2 = a.accel_mps2;
    tr.lane_change = allowed ? a.lane_change : 0;
    tr.reward = step.reward;
    tr.cost = step.cost;
    tr.next_state = step.state;
    tr.terminated = false;  // the time limit truncates
    tr.lane_change_allowed = allowed;
    tr.next_lane_change_allowed = task.lane_change_allowed();
    agent->observe(tr);
    episode_cost += step.cost;
    s = step.state;
    if (step.done) {
      agent->record_episode_cost(episode_cost);
      episode_cost = 0;
      s = task.reset(env_rng);
    }
    if (t >= config.learning_starts) agent->update();
  }
  return agent;
}

TEST(Learning, PasacBeatsRandomAndPidLagHoldsTheCostDown) {
  const int steps = 6000;
  PasacAgent random_actor(task_config(Algorithm::kPasac), task_low(), task_high());
  const Score random = evaluate([&](const auto&, bool allowed) { return random_actor.random_action(allowed); }, 50, 5);

  auto pasac = train(Algorithm::kPasac, steps);
  const Score pasac_score = evaluate([&](const auto& s, bool allowed) { return pasac->act(s, allowed, true); }, 50, 5);
  auto pidlag = train(Algorithm::kPasacPidLag, steps);
  const Score pidlag_score = evaluate([&](const auto& s, bool allowed) { return pidlag->act(s, allowed, true); }, 50, 5);
  std::printf("random: return %.2f cost %.2f | PASAC: return %.2f cost %.2f | PASAC-PIDLag: return %.2f cost %.2f lambda %.3f\n",
              random.mean_return, random.mean_cost, pasac_score.mean_return, pasac_score.mean_cost,
              pidlag_score.mean_return, pidlag_score.mean_cost, pidlag->lambda());

  // PASAC: return clearly above random (random is about -15 per episode).
  EXPECT_GT(pasac_score.mean_return, random.mean_return + 15.0);
  // PASAC ignores the cost and speeds most of the time.
  EXPECT_GT(pasac_score.mean_cost, 12.0);
  // PASAC-PIDLag: cost pushed down towards the limit (2 per episode), far below PASAC's.
  EXPECT_LT(pidlag_score.mean_cost, 6.0);
  EXPECT_LT(pidlag_score.mean_cost, 0.5 * pasac_score.mean_cost);
  EXPECT_GT(pidlag->lambda(), 0.0);
  // ... while still doing better than random.
  EXPECT_GT(pidlag_score.mean_return, random.mean_return + 5.0);
}

TEST(Learning, BothLaneChangeHeadLossesLearnToLeaveAHazardLane) {
  // On allowed steps in a hazard lane beside a clear one, changing lane pays about 1 per step until the hazard
  // moves; a random head changes on half of them. Both losses learn to change on almost all.
  const int steps = 6000;
  for (const auto loss : {LaneChangeHeadLoss::kReverseKl, LaneChangeHeadLoss::kForwardKl}) {
    auto agent = train(Algorithm::kPasac, steps, loss);
    const Score score = evaluate([&](const auto& s, bool allowed) { return agent->act(s, allowed, true); }, 50, 5);
    std::printf("%s: return %.2f, escapes %d, missed %d\n", lane_change_head_loss_name(loss).c_str(),
                score.mean_return, score.escapes, score.missed_escapes);
    ASSERT_GT(score.escapes + score.missed_escapes, 20) << "too few hazard states to judge";
    EXPECT_LT(score.missed_escapes, 0.1 * (score.escapes + score.missed_escapes)) << lane_change_head_loss_name(loss);
    EXPECT_GT(score.mean_return, 0.0) << lane_change_head_loss_name(loss);
  }
}

// A task whose best acceleration jumps with an input: the flag in state[0] flips with probability 0.2 per step and
// the reward -|a - (flag ? 4 : -4)| / 4 wants +4 m/s^2 while it is set and -4 while it is not.
struct FlagFollowTask {
  bool flag = false;
  std::array<double, 10> state() const { return {flag ? 1.0 : 0.0, 0, 0, 0, 0, 0, 0, 0, 0, 0}; }
};

// PASAC trained on FlagFollowTask for env_steps with this smoothness weight; returns the mean |a(s) - a(s')| of its
// deterministic command over the flag's flips.
double command_jump_at_flips(double smoothness_weight, int env_steps) {
  PasacConfig config = task_config(Algorithm::kPasac);
  config.action_smoothness_weight = smoothness_weight;
  PasacAgent agent(config, task_low(), task_high());
  FlagFollowTask task;
  Rng rng(31);
  for (int t = 0; t < env_steps; ++t) {
    const auto s = task.state();
    const HybridAction a = t < config.learning_starts ? agent.random_action(false) : agent.act(s, false, false);
    Transition tr;
    tr.state = s;
    tr.accel_mps2 = a.accel_mps2;
    tr.reward = -std::abs(a.accel_mps2 - (task.flag ? 4.0 : -4.0)) / 4.0;
    if (rng.uniform01() < 0.2) task.flag = !task.flag;
    const auto next = task.state();  // named: the span must not outlive it
    tr.next_state = next;
    agent.observe(tr);
    if (t >= config.learning_starts) agent.update();
  }
  const FlagFollowTask on{true}, off{false};
  const double up = agent.act(on.state(), false, true).accel_mps2, down = agent.act(off.state(), false, true).accel_mps2;
  std::printf("smoothness weight %.1f: command %.2f with the flag, %.2f without\n", smoothness_weight, up, down);
  return std::abs(up - down);
}

TEST(Learning, TheSmoothnessTermShrinksTheCommandsJumpWhereTheBestCommandJumps) {
  // Without the term the policy follows the flag (the best commands are 8 m/s^2 apart); with w = 2 per (m/s^2)^2 a
  // jump of d costs 2 d^2 per flip, so the commands at the two flag values come much closer.
  const double plain = command_jump_at_flips(0.0, 5000);
  const double smooth = command_jump_at_flips(2.0, 5000);
  EXPECT_GT(plain, 5.0);
  EXPECT_LT(smooth, 0.5 * plain);
}

}  // namespace
}  // namespace lc::agent
