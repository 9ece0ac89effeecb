// The gradient-ascent Lagrange multiplier of PASAC-Lag: Adam's steps by hand, direction, bounds, bad input,
// a restored state. The four algorithms' names and settings, and which multiplier each agent moves.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <memory>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "agent_fixture.hpp"
#include "lagrange_multiplier.hpp"
#include "rng.hpp"

namespace lc::agent {
namespace {

LagrangeSettings settings(double lambda_lr = 0.01) {
  LagrangeSettings s;
  s.cost_limit = 2.0;
  s.lambda_init = 0.5;
  s.lambda_lr = lambda_lr;
  return s;
}

TEST(LagrangeMultiplier, FirstTwoStepsAreAdamsByHand) {
  LagrangeMultiplier lag(settings());
  EXPECT_EQ(lag.lambda(), 0.5);
  // Jc = 5: gradient g = d - Jc = -3; m = 0.1 g, v = 0.001 g^2; bias-corrected m / sqrt(v) = g / |g|.
  const double g1 = -3.0;
  double m = 0.1 * g1, v = 0.001 * g1 * g1;
  double expected = 0.5 - 0.01 / 0.1 * m / (std::sqrt(v) / std::sqrt(0.001) + 1e-8);
  EXPECT_DOUBLE_EQ(lag.update(5.0), expected);
  EXPECT_NEAR(lag.lambda(), 0.51, 1e-9);
  // Jc = 1: g = 1.
  const double g2 = 1.0;
  m = 0.9 * m + 0.1 * g2;
  v = 0.999 * v + 0.001 * g2 * g2;
  const double bc1 = 1.0 - 0.9 * 0.9, bc2 = 1.0 - 0.999 * 0.999;
  expected -= 0.01 / bc1 * m / (std::sqrt(v) / std::sqrt(bc2) + 1e-8);
  EXPECT_NEAR(lag.update(1.0), expected, 1e-15);
  EXPECT_EQ(lag.state().steps, 2u);
  EXPECT_NEAR(lag.state().first_moment, m, 1e-15);
  EXPECT_NEAR(lag.state().second_moment, v, 1e-15);
}

TEST(LagrangeMultiplier, RisesWhileJcIsAboveTheLimitAndFallsWhileBelow) {
  LagrangeMultiplier lag(settings());
  double previous = lag.lambda();
  for (int t = 0; t < 50; ++t) {  // Jc = 4 > d = 2
    const double now = lag.update(4.0);
    EXPECT_GT(now, previous) << "update " << t;
    previous = now;
  }
  // Adam's step is about lambda_lr per update whatever the error's size.
  EXPECT_NEAR(previous, 0.5 + 50 * 0.01, 1e-6);
  // Below the limit: momentum carries lambda up for a few updates, then it falls every update.
  int rising = 0;
  for (int t = 0; t < 60; ++t) {
    const double now = lag.update(0.5);
    if (now >= previous) ++rising;
    if (t >= 20) {
      EXPECT_LT(now, previous) << "update " << t;
    }
    previous = now;
  }
  EXPECT_LT(rising, 20);
  EXPECT_LT(previous, 1.0);
}

TEST(LagrangeMultiplier, StaysInsideZeroAndLambdaMax) {
  LagrangeSettings s = settings(0.2);
  s.lambda_max = 1.3;
  LagrangeMultiplier lag(s);
  Rng rng(5);
  bool hit_top = false, hit_bottom = false;
  for (int t = 0; t < 400; ++t) {
    // Long stretches above and below the limit, so that both bounds are reached.
    const double jc = (t / 50) % 2 == 0 ? rng.uniform(3.0, 9.0) : rng.uniform(0.0, 1.0);
    const double lambda = lag.update(jc);
    ASSERT_GE(lambda, 0.0) << "update " << t;
    ASSERT_LE(lambda, 1.3) << "update " << t;
    hit_top = hit_top || lambda == 1.3;
    hit_bottom = hit_bottom || lambda == 0.0;
  }
  EXPECT_TRUE(hit_top);
  EXPECT_TRUE(hit_bottom);
  // Unbounded by default.
  LagrangeMultiplier unbounded(settings(0.5));
  for (int t = 0; t < 100; ++t) unbounded.update(10.0);
  EXPECT_GT(unbounded.lambda(), 40.0);
  EXPECT_EQ(LagrangeSettings{}.lambda_max, std::numeric_limits<double>::infinity());
}

// The message of the std::invalid_argument that f throws ("" if none).
template <class F>
std::string invalid_argument_of(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(LagrangeMultiplier, RefusesNonFiniteJcAndBadSettings) {
  LagrangeMultiplier lag(settings());
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
    const std::string message = invalid_argument_of([&] { lag.update(bad); });
    EXPECT_NE(message.find("LagrangeMultiplier::update: Jc is not finite"), std::string::npos) << message;
  }
  EXPECT_EQ(lag.state().steps, 0u);
  EXPECT_EQ(lag.lambda(), 0.5);
  LagrangeSettings s = settings();
  s.lambda_max = 0.25;  // below lambda_init
  EXPECT_NE(invalid_argument_of([&] { LagrangeMultiplier{s}; }).find("pid.lambda_max"), std::string::npos);
  s = settings(0.0);
  EXPECT_NE(invalid_argument_of([&] { LagrangeMultiplier{s}; }).find("lag.lambda_lr"), std::string::npos);
  s = settings(std::nan(""));
  EXPECT_NE(invalid_argument_of([&] { LagrangeMultiplier{s}; }).find("lag.lambda_lr"), std::string::npos);
  s = settings();
  s.cost_limit = -1.0;
  EXPECT_NE(invalid_argument_of([&] { LagrangeMultiplier{s}; }).find("pid.cost_limit"), std::string::npos);
}

TEST(LagrangeMultiplier, RestoredStateContinuesIdentically) {
  LagrangeSettings s = settings(0.05);
  s.lambda_max = 3.0;
  LagrangeMultiplier straight(s), first(s);
  Rng rng(8);
  std::vector<double> jc(60);
  for (auto& x : jc) x = rng.uniform(0.0, 5.0);
  for (std::size_t t = 0; t < 20; ++t) {
    straight.update(jc[t]);
    first.update(jc[t]);
  }
  LagrangeMultiplier resumed(s);
  resumed.set_state(first.state());
  for (std::size_t t = 20; t < jc.size(); ++t) EXPECT_EQ(straight.update(jc[t]), resumed.update(jc[t])) << t;
  EXPECT_EQ(straight.state().second_moment, resumed.state().second_moment);
  LagrangeState bad = first.state();
  bad.lambda = 3.5;  // above lambda_max
  EXPECT_NE(invalid_argument_of([&] { resumed.set_state(bad); }).find("lambda 3.5"), std::string::npos);
  bad = first.state();
  bad.second_moment = -1.0;
  EXPECT_THROW(resumed.set_state(bad), std::invalid_argument);
}

TEST(Algorithm, NamesParseAndRoundTrip) {
  for (const Algorithm a : {Algorithm::kPasac, Algorithm::kPasacPidLag, Algorithm::kPasacLag, Algorithm::kPasacPenalty})
    EXPECT_EQ(parse_algorithm(algorithm_name(a)), a);
  EXPECT_EQ(algorithm_name(Algorithm::kPasacLag), "pasac_lag");
  EXPECT_EQ(algorithm_name(Algorithm::kPasacPenalty), "pasac_penalty");
  EXPECT_EQ(parse_algorithm("pasac-lag"), Algorithm::kPasacLag);
  EXPECT_EQ(parse_algorithm("pasac-penalty"), Algorithm::kPasacPenalty);
  const std::string message = invalid_argument_of([] { parse_algorithm("sac_lag"); });
  EXPECT_NE(message.find("unknown algorithm 'sac_lag' (expected pasac, pasac_pidlag, pasac_lag or pasac_penalty)"),
            std::string::npos)
      << message;
  PasacConfig c;
  for (const Algorithm a : {Algorithm::kPasacPidLag, Algorithm::kPasacLag, Algorithm::kPasacPenalty}) {
    c.algorithm = a;
    EXPECT_TRUE(c.uses_cost()) << algorithm_name(a);
  }
  c.algorithm = Algorithm::kPasac;
  EXPECT_FALSE(c.uses_cost());
}

TEST(PasacConfig, ChecksTheMultipliersSettingsNamingTheKey) {
  const PasacConfig defaults;
  EXPECT_EQ(defaults.pid.lambda_max, kUnboundedLambda);
  EXPECT_EQ(defaults.lag.lambda_lr, 1e-4);
  EXPECT_EQ(defaults.penalty.lambda, 1.0);
  EXPECT_NO_THROW(defaults.validate());
  const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
  const std::vector<std::pair<std::function<void(PasacConfig&)>, std::string>> cases{
      {[&](PasacConfig& c) { c.pid.lambda_max = nan; }, "pid.lambda_max must be a number >= 0"},
      {[](PasacConfig& c) { c.pid.lambda_max = -1.0; }, "pid.lambda_max must be a number >= 0"},
      {[](PasacConfig& c) { c.pid.lambda_max = 0.0005; }, "pid.lambda_max (0.000500) must be >= pid.lambda_init (0.001000)"},
      {[](PasacConfig& c) { c.lag.lambda_lr = 0.0; }, "lag.lambda_lr must be a finite number > 0"},
      {[&](PasacConfig& c) { c.lag.lambda_lr = inf; }, "lag.lambda_lr must be a finite number > 0"},
      {[](PasacConfig& c) { c.penalty.lambda = -0.1; }, "penalty.lambda must be a finite number >= 0"},
      {[&](PasacConfig& c) { c.penalty.lambda = inf; }, "penalty.lambda must be a finite number >= 0"},
      {[](PasacConfig& c) { c.algorithm = static_cast<Algorithm>(4); }, "algorithm unknown"},
  };
  for (const auto& [change, needle] : cases) {
    PasacConfig c;
    change(c);
    const std::string message = invalid_argument_of([&] { c.validate(); });
    EXPECT_NE(message.find(needle), std::string::npos) << "expected '" << needle << "', got '" << message << "'";
  }
  PasacConfig bounded;
  bounded.pid.lambda_max = 0.001;  // equal to lambda_init: allowed
  EXPECT_NO_THROW(bounded.validate());
}

TEST(CostAlgorithms, EachTrainsTheCostCriticAndMovesOnlyItsOwnMultiplier) {
  for (const Algorithm algorithm : {Algorithm::kPasacPidLag, Algorithm::kPasacLag, Algorithm::kPasacPenalty}) {
    PasacConfig config = test::tiny_agent_config(algorithm);
    config.lag.lambda_lr = 0.03;
    config.penalty.lambda = 0.6;
    PasacAgent agent(config, test::state_low(), test::state_high());
    Rng data(2);
    test::feed(agent, 40, data);
    const nn::Vector<float> qc_before = agent.learner().qc.params();
    for (int i = 0; i < 5; ++i) {
      const UpdateMetrics m = agent.update();
      EXPECT_EQ(m.lambda, agent.lambda());
    }
    const std::string name = algorithm_name(algorithm);
    EXPECT_FALSE(agent.learner().qc.params() == qc_before) << name << ": the cost critic did not train";
    switch (algorithm) {
      case Algorithm::kPasacPidLag:
        EXPECT_EQ(agent.lambda(), agent.pid().lambda());
        EXPECT_EQ(agent.pid().state().updates, 5u);
        EXPECT_EQ(agent.lagrange().state().steps, 0u);
        break;
      case Algorithm::kPasacLag:
        EXPECT_EQ(agent.lambda(), agent.lagrange().lambda());
        EXPECT_NEAR(agent.lambda(), 0.001 + 5 * 0.03, 1e-6);  // feed's costs (about 2.5) are above d = 0
        EXPECT_EQ(agent.lagrange().state().steps, 5u);
        EXPECT_EQ(agent.pid().state().updates, 0u);
        break;
      default:
        EXPECT_EQ(agent.lambda(), 0.6);
        EXPECT_EQ(agent.pid().state().updates, 0u);
        EXPECT_EQ(agent.lagrange().state().steps, 0u);
    }
  }
  PasacAgent pasac(test::tiny_agent_config(Algorithm::kPasac), test::state_low(), test::state_high());
  EXPECT_EQ(pasac.lambda(), 0.0);
}

TEST(CostAlgorithms, ShareTheActorLossAtTheSameLambda) {
  // The first gradient step uses lambda_init (PIDLag, Lag) or penalty.lambda: set equal, the three steps are the
  // same bit for bit; only the multiplier's rule after it differs.
  std::vector<std::unique_ptr<PasacAgent>> agents;
  for (const Algorithm algorithm : {Algorithm::kPasacPidLag, Algorithm::kPasacLag, Algorithm::kPasacPenalty}) {
    PasacConfig config = test::tiny_agent_config(algorithm);
    config.pid.lambda_init = 0.75;
    config.penalty.lambda = 0.75;
    agents.push_back(std::make_unique<PasacAgent>(config, test::state_low(), test::state_high()));
    Rng data(3);
    test::feed(*agents.back(), 40, data);
  }
  std::vector<UpdateMetrics> metrics;
  for (auto& agent : agents) metrics.push_back(agent->update());
  for (std::size_t i = 1; i < agents.size(); ++i) {
    EXPECT_EQ(metrics[i].actor.actor_loss, metrics[0].actor.actor_loss);
    EXPECT_EQ(metrics[i].actor.loss_c, metrics[0].actor.loss_c);
    EXPECT_EQ(metrics[i].critic.qc_loss, metrics[0].critic.qc_loss);
    EXPECT_TRUE(agents[i]->learner().actor.params() == agents[0]->learner().actor.params());
  }
  EXPECT_EQ(metrics[2].lambda, 0.75);
  EXPECT_NE(metrics[0].lambda, 0.75);
  EXPECT_NE(metrics[1].lambda, 0.75);
}

}  // namespace
}  // namespace lc::agent
