// The cost algorithms on a small constrained task (no SUMO), driving PasacAgent directly: PASAC-PIDLag and
// PASAC-Lag hold the mean episode cost at its limit d > 0, and lambda follows the sign of Jc - d; with d = 0 the
// PID can only ratchet up; a larger fixed penalty (PASAC-Penalty) costs less than a smaller one.
//
// The task: episodes of kHorizon steps; state[0] = step / kHorizon, the other 9 entries constant. With
// a_n = (a_c - b) / k in [-1, 1] (the actor's tanh-space acceleration), the reward is a_n and the cost
// max(0, a_n)^2 per step, whatever the lane-change action; the time limit truncates every episode (never
// terminated). Unconstrained, a_n = 1 earns 20 at an episode cost of 20; with d = 5 the Lagrangian optimum
// maximises a_n - lambda a_n^2, a_n = 1 / (2 lambda), which is 0.5 (cost 0.25 per step) at lambda = 1
// (somewhat higher here, as the policy's spread adds to the cost).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include "pasac_agent.hpp"

namespace lc::agent {
namespace {

constexpr int kHorizon = 20;           // steps per episode
constexpr double kCostLimit = 5.0;     // d, cost per episode

std::vector<double> toy_low() { return std::vector<double>(10, 0.0); }
std::vector<double> toy_high() { return std::vector<double>(10, 1.0); }

// The raw state at step t of an episode.
std::array<double, 10> toy_state(int t) {
  std::array<double, 10> s;
  s.fill(0.5);
  s[0] = static_cast<double>(t) / kHorizon;
  return s;
}

// Tiny networks, a short warm-up, the test's own PID gains and Lag step size.
PasacConfig toy_config(Algorithm algorithm, double cost_limit, std::uint64_t seed) {
  PasacConfig c;
  c.algorithm = algorithm;
  c.actor_hidden = {32, 32};
  c.critic_hidden = {32, 32};
  c.batch_size = 32;
  c.buffer_capacity = 50000;
  c.learning_starts = 200;
  c.gamma = 0.5;
  c.alpha = 0.05;
  c.actor_lr = 1e-3;
  c.critic_lr = 1e-3;
  c.tau = 0.02;
  c.jc_window_episodes = 5;
  c.pid.kp = 0.05;
  c.pid.ki = 1e-3;
  c.pid.kd = 0.0;
  c.pid.cost_limit = cost_limit;
  c.pid.lambda_init = 0.0;
  c.lag.lambda_lr = 2e-3;
  c.seed = seed;
  return c;
}

// What a run records.
struct ToyRun {
  std::vector<double> episode_costs;  // undiscounted cost of every finished episode, in order
  std::vector<double> jc;             // Jc of each update (UpdateMetrics::jc), one per gradient step
  std::vector<double> lambda;         // lambda after each update
  std::vector<double> integral;       // the PID's I after each update
  double lambda_before_updates = 0;   // lambda before the first update
};

// Trains for env_steps steps, one gradient step per env step from learning_starts on, recording every update.
ToyRun train_toy(const PasacConfig& config, int env_steps) {
  PasacAgent agent(config, toy_low(), toy_high());
  ToyRun run;
  run.lambda_before_updates = agent.lambda();
  run.jc.reserve(static_cast<std::size_t>(env_steps));
  run.lambda.reserve(static_cast<std::size_t>(env_steps));
  run.integral.reserve(static_cast<std::size_t>(env_steps));
  int t = 0;
  double episode_cost = 0.0;
  for (int step = 0; step < env_steps; ++step) {
    const auto s = toy_state(t), next = toy_state(t + 1);
    const bool allowed = t % kDecisionPeriodSteps == 0;
    const int to_decision = (kDecisionPeriodSteps - t % kDecisionPeriodSteps) % kDecisionPeriodSteps;
    const HybridAction a = step < config.learning_starts ? agent.random_action(allowed)
                                                         : agent.act(s, allowed, false, to_decision);
    const double a_n = (a.accel_mps2 - config.accel_bias) / config.accel_scale;
    Transition tr;
    tr.state = s;
    tr.accel_mps2 = a.accel_mps2;
    tr.lane_change = a.lane_change;
    tr.reward = a_n;
    tr.cost = std::max(0.0, a_n) * std::max(0.0, a_n);
    tr.next_state = next;
    tr.terminated = false;
    tr.lane_change_allowed = allowed;
    tr.next_lane_change_allowed = (t + 1) % kDecisionPeriodSteps == 0;
    tr.steps_to_decision = to_decision;
    tr.next_steps_to_decision = (kDecisionPeriodSteps - (t + 1) % kDecisionPeriodSteps) % kDecisionPeriodSteps;
    agent.observe(tr);
    episode_cost += tr.cost;
    if (++t == kHorizon) {
      agent.record_episode_cost(episode_cost);
      run.episode_costs.push_back(episode_cost);
      episode_cost = 0.0;
      t = 0;
    }
    if (step >= config.learning_starts) {
      const UpdateMetrics m = agent.update();
      run.jc.push_back(m.jc);
      run.lambda.push_back(m.lambda);
      run.integral.push_back(agent.pid().state().integral);
    }
  }
  return run;
}

// Mean of the last n values.
double mean_of_last(const std::vector<double>& v, std::size_t n) {
  n = std::min(n, v.size());
  return std::accumulate(v.end() - static_cast<std::ptrdiff_t>(n), v.end(), 0.0) / static_cast<double>(n);
}

// A maximal run of consecutive updates whose Jc is on one side of d.
struct Phase {
  std::size_t first = 0, last = 0;  // update indices, inclusive
  bool above = false;               // Jc > d throughout (else Jc < d)
};

// The phases of a run (updates with Jc == d belong to none).
std::vector<Phase> phases(const ToyRun& run, double d) {
  std::vector<Phase> out;
  for (std::size_t i = 0; i < run.jc.size(); ++i) {
    if (run.jc[i] == d) continue;
    const bool above = run.jc[i] > d;
    if (!out.empty() && out.back().above == above && out.back().last + 1 == i)
      out.back().last = i;
    else
      out.push_back({i, i, above});
  }
  return out;
}

// lambda before update i's own multiplier step.
double lambda_before(const ToyRun& run, std::size_t i) { return i == 0 ? run.lambda_before_updates : run.lambda[i - 1]; }

constexpr int kEnvSteps = 12000;  // 600 episodes
constexpr std::size_t kLastEpisodes = 200;

// The checks of a run that should hold its cost at d > 0 with the multiplier following Jc - d.
void expect_holds_the_limit(const ToyRun& run, const char* name) {
  const double last_cost = mean_of_last(run.episode_costs, kLastEpisodes);
  std::printf("%s: first 10 episodes cost %.2f, last %zu %.2f (d = %.1f), final lambda %.3f\n", name,
              std::accumulate(run.episode_costs.begin(), run.episode_costs.begin() + 10, 0.0) / 10, kLastEpisodes,
              last_cost, kCostLimit, run.lambda.back());
  EXPECT_GT(last_cost, 0.75 * kCostLimit) << name;
  EXPECT_LT(last_cost, 1.25 * kCostLimit) << name;
  // lambda settles near the Lagrangian optimum: about 1.05 with alpha = 0.05, as the policy's spread (a variance of
  // about alpha / (2 lambda)) adds to the cost of a_n = 1 / (2 lambda).
  const double last_lambda = mean_of_last(run.lambda, run.lambda.size() / 3);
  EXPECT_GT(last_lambda, 0.7) << name;
  EXPECT_LT(last_lambda, 1.5) << name;
  // lambda rose over the first phase above d, long enough to matter, and fell over a later phase below it.
  const auto all = phases(run, kCostLimit);
  bool rose = false, fell = false;
  for (const Phase& p : all) {
    if (p.last - p.first < 20) continue;
    const double change = run.lambda[p.last] - lambda_before(run, p.first);
    if (p.above && !rose) {
      EXPECT_GT(change, 0.0) << name << ": lambda did not rise over updates " << p.first << "-" << p.last;
      rose = true;
    }
    if (!p.above && rose && change < 0.0) fell = true;
  }
  EXPECT_TRUE(rose) << name << ": no phase with Jc above d";
  EXPECT_TRUE(fell) << name << ": lambda never fell over a phase with Jc below d";
}

TEST(ConstrainedLearning, PidLagHoldsTheEpisodeCostAtItsLimit) {
  for (const std::uint64_t seed : {1, 2}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const PasacConfig config = toy_config(Algorithm::kPasacPidLag, kCostLimit, seed);
    const ToyRun run = train_toy(config, kEnvSteps);
    expect_holds_the_limit(run, "pasac_pidlag");
    // Update by update: while Jc holds still (between finished episodes) and nothing is clamped, the positional
    // PID with Kd = 0 moves lambda by exactly Ki (Jc - d), so up above d and down below it.
    int checked_up = 0, checked_down = 0;
    for (std::size_t i = 1; i < run.jc.size(); ++i) {
      if (run.jc[i] != run.jc[i - 1] || run.lambda[i] == 0.0 || run.lambda[i - 1] == 0.0 || run.integral[i] == 0.0)
        continue;
      const double e = run.jc[i] - kCostLimit;
      ASSERT_NEAR(run.lambda[i] - run.lambda[i - 1], config.pid.ki * e, 1e-12) << "update " << i;
      (e > 0 ? checked_up : checked_down) += 1;
    }
    EXPECT_GT(checked_up, 100);
    EXPECT_GT(checked_down, 100);
  }
}

TEST(ConstrainedLearning, PidLagWithZeroLimitOnlyRatchetsUp) {
  // With d = 0 the error Jc - d is never negative: the integral never decreases, and lambda = Kp Jc + I never
  // falls more than Kp max(Jc) below the highest value it has had (it cannot come back down once raised).
  const PasacConfig config = toy_config(Algorithm::kPasacPidLag, 0.0, 1);
  const ToyRun run = train_toy(config, kEnvSteps);
  const double max_jc = *std::max_element(run.jc.begin(), run.jc.end());
  double highest = run.lambda_before_updates;
  for (std::size_t i = 0; i < run.jc.size(); ++i) {
    if (i > 0) {
      ASSERT_GE(run.integral[i], run.integral[i - 1]) << "the integral fell at update " << i;
    }
    ASSERT_GE(run.lambda[i], highest - config.pid.kp * max_jc - 1e-12) << "lambda fell back at update " << i;
    highest = std::max(highest, run.lambda[i]);
  }
  const double last_cost = mean_of_last(run.episode_costs, kLastEpisodes);
  std::printf("pasac_pidlag d = 0: last %zu episodes cost %.2f, final lambda %.3f, I %.3f\n", kLastEpisodes, last_cost,
              run.lambda.back(), run.integral.back());
  // The ratchet drives the cost far below what the d = 5 run settles at, and lambda ends near its highest.
  EXPECT_LT(last_cost, 0.5 * kCostLimit);
  EXPECT_GE(run.lambda.back(), highest - config.pid.kp * max_jc);
  EXPECT_GT(run.integral.back(), run.integral[run.integral.size() / 2]);
}

TEST(ConstrainedLearning, LagHoldsTheEpisodeCostAtItsLimit) {
  for (const std::uint64_t seed : {1, 2}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const ToyRun run = train_toy(toy_config(Algorithm::kPasacLag, kCostLimit, seed), kEnvSteps);
    expect_holds_the_limit(run, "pasac_lag");
    // The PID stays idle (its I stays at lambda_init = 0); lambda never goes below 0.
    EXPECT_TRUE(std::all_of(run.integral.begin(), run.integral.end(), [](double x) { return x == 0.0; }));
    EXPECT_TRUE(std::all_of(run.lambda.begin(), run.lambda.end(), [](double x) { return x >= 0.0; }));
  }
}

TEST(ConstrainedLearning, LargerFixedPenaltyCostsLess) {
  const int steps = 6000;
  double cost[2] = {0, 0};
  const double lambdas[2] = {0.1, 4.0};
  for (int k = 0; k < 2; ++k) {
    PasacConfig config = toy_config(Algorithm::kPasacPenalty, kCostLimit, 1);
    config.penalty.lambda = lambdas[k];
    const ToyRun run = train_toy(config, steps);
    EXPECT_TRUE(std::all_of(run.lambda.begin(), run.lambda.end(), [&](double x) { return x == lambdas[k]; }));
    cost[k] = mean_of_last(run.episode_costs, 100);
  }
  std::printf("pasac_penalty: lambda %.1f costs %.2f per episode, lambda %.1f %.2f\n", lambdas[0], cost[0], lambdas[1],
              cost[1]);
  // a_n = 1 / (2 lambda) clipped to 1: cost about 20 per episode at lambda 0.1, about 20 / 64 at lambda 4.
  EXPECT_GT(cost[0], 12.0);
  EXPECT_LT(cost[1], 2.0);
  EXPECT_LT(cost[1], 0.25 * cost[0]);
}

}  // namespace
}  // namespace lc::agent
