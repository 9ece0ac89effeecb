// PID Lagrangian sequences for both forms against hand-computed values; the smoothed P and D terms; lambda_max.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "pasac_config.hpp"
#include "pid_lagrangian.hpp"
#include "rng.hpp"

namespace lc::agent {
namespace {

PidConfig gains(PidForm form) {
  PidConfig c;
  c.kp = 0.5;
  c.ki = 0.1;
  c.kd = 0.2;
  c.cost_limit = 1.0;
  c.lambda_init = 0.001;
  c.form = form;
  return c;
}

TEST(PidLagrangian, PositionalSequence) {
  PidLagrangian pid(gains(PidForm::kPositional));
  EXPECT_DOUBLE_EQ(pid.lambda(), 0.001);
  EXPECT_DOUBLE_EQ(pid.state().integral, 0.001);
  // Jc = 3: e = 2, I = 0.001 + 0.2 = 0.201, de = 3 - 0 -> lambda = 1 + 0.201 + 0.6.
  EXPECT_NEAR(pid.update(3.0), 1.801, 1e-12);
  // Jc = 2: e = 1, I = 0.301, de = -1 clipped to 0 -> 0.5 + 0.301.
  EXPECT_NEAR(pid.update(2.0), 0.801, 1e-12);
  // Jc = 0: e = -1, I = 0.201, lambda = max(0, -0.5 + 0.201) = 0.
  EXPECT_NEAR(pid.update(0.0), 0.0, 1e-12);
  EXPECT_NEAR(pid.state().integral, 0.201, 1e-12);
  // Jc = 0: I = 0.101, lambda 0.
  EXPECT_NEAR(pid.update(0.0), 0.0, 1e-12);
  // I never goes below 0.
  pid.update(0.0);
  pid.update(0.0);
  EXPECT_DOUBLE_EQ(pid.state().integral, 0.0);
  // Jc = 5: e = 4, I = 0.4, de = 5 -> 2 + 0.4 + 1.
  EXPECT_NEAR(pid.update(5.0), 3.4, 1e-12);
  EXPECT_EQ(pid.state().updates, 7u);
  EXPECT_DOUBLE_EQ(pid.state().previous_jc, 5.0);
}

TEST(PidLagrangian, IncrementalSequence) {
  PidLagrangian pid(gains(PidForm::kIncremental));
  EXPECT_DOUBLE_EQ(pid.state().integral, 0.0);
  // Jc = 3: e = 2, I = 2, de = 3: 0.001 + 1 + 0.2 + 0.6.
  EXPECT_NEAR(pid.update(3.0), 1.801, 1e-12);
  // Jc = 2: e = 1, I = 3, de = -1: 1.801 + 0.5 + 0.3 - 0.2.
  EXPECT_NEAR(pid.update(2.0), 2.401, 1e-12);
  // Jc = 0: e = -1, I = 2, de = -2: 2.401 - 0.5 + 0.2 - 0.4.
  EXPECT_NEAR(pid.update(0.0), 1.701, 1e-12);
  // Jc = 0: e = -1, I = 1, de = 0: 1.701 - 0.5 + 0.1.
  EXPECT_NEAR(pid.update(0.0), 1.301, 1e-12);
  // A large negative error clips lambda at 0.
  EXPECT_DOUBLE_EQ(pid.update(-100.0), 0.0);
}

TEST(PidLagrangian, IncrementalGrowsWithoutBoundAtZeroLimitPositionalLinearly) {
  PidConfig c = gains(PidForm::kIncremental);
  c.cost_limit = 0.0;
  PidLagrangian incremental(c);
  c.form = PidForm::kPositional;
  PidLagrangian positional(c);
  double inc = 0, pos = 0;
  for (int t = 1; t <= 100; ++t) {
    inc = incremental.update(1.0);
    pos = positional.update(1.0);
  }
  // Incremental: lambda_t = lambda_{t-1} + Kp + Ki t (+ Kd once): quadratic in t.
  EXPECT_NEAR(inc, 0.001 + 100 * 0.5 + 0.1 * 100 * 101 / 2 + 0.2, 1e-9);
  // Positional: lambda = Kp + I, I = 0.001 + Ki t: linear in t.
  EXPECT_NEAR(pos, 0.5 + 0.001 + 0.1 * 100, 1e-9);
}

TEST(PidLagrangian, RejectsNonFiniteCost) {
  PidLagrangian pid(gains(PidForm::kPositional));
  EXPECT_THROW(pid.update(std::nan("")), std::invalid_argument);
}

// The update before the smoothing settings existed, written out: P on e, D on Jc - previous Jc.
struct UnsmoothedPid {
  PidConfig c;
  double integral, previous_jc = 0.0, lambda;
  explicit UnsmoothedPid(const PidConfig& config)
      : c(config), integral(config.form == PidForm::kPositional ? config.lambda_init : 0.0), lambda(config.lambda_init) {}
  double update(double jc) {
    const double e = jc - c.cost_limit, de = jc - previous_jc;
    if (c.form == PidForm::kPositional) {
      integral = std::max(0.0, integral + c.ki * e);
      lambda = std::max(0.0, c.kp * e + integral + c.kd * std::max(0.0, de));
    } else {
      integral += e;
      lambda = std::max(0.0, lambda + c.kp * e + c.ki * integral + c.kd * de);
    }
    previous_jc = jc;
    return lambda;
  }
};

TEST(PidLagrangian, DefaultSmoothingReproducesTheUnsmoothedSequenceExactly) {
  for (const PidForm form : {PidForm::kPositional, PidForm::kIncremental}) {
    const PidConfig c = gains(form);
    ASSERT_EQ(c.delta_p_ema_alpha, 0.0);
    ASSERT_EQ(c.delta_d_ema_alpha, 0.0);
    ASSERT_EQ(c.d_delay_updates, 1);
    PidLagrangian pid(c);
    UnsmoothedPid reference(c);
    Rng rng(17);
    for (int t = 0; t < 500; ++t) {
      // Jc as the window mean moves: held for a while, then a jump up or down.
      const double jc = t % 7 == 0 ? rng.uniform(0.0, 3.0) : reference.previous_jc;
      EXPECT_EQ(pid.update(jc), reference.update(jc)) << pid_form_name(form) << " update " << t;
      EXPECT_EQ(pid.state().integral, reference.integral);
      EXPECT_EQ(pid.state().previous_jc, reference.previous_jc);
    }
  }
}

// Gains that expose one term: lambda = max(0, kp P + I + kd D) with I held at 0.
PidConfig one_term(double kp, double kd) {
  PidConfig c;
  c.kp = kp;
  c.ki = 0.0;
  c.kd = kd;
  c.cost_limit = 1.0;
  c.lambda_init = 0.0;
  return c;
}

TEST(PidLagrangian, SmoothedProportionalTermMovesFivePercentPerUpdate) {
  PidConfig c = one_term(1.0, 0.0);
  c.delta_p_ema_alpha = 0.95;
  PidLagrangian pid(c);
  // A step change of e from 0 to 2 (Jc = 3): P covers 5 % of the remaining gap per update.
  double p = 0.0;
  for (int t = 1; t <= 60; ++t) {
    const double next = pid.update(3.0);
    EXPECT_NEAR(next - p, 0.05 * (2.0 - p), 1e-12) << "update " << t;
    EXPECT_NEAR(next, 2.0 * (1.0 - std::pow(0.95, t)), 1e-12) << "update " << t;
    EXPECT_EQ(next, pid.state().p_ema);
    p = next;
  }
  // And back: e = -1 (Jc = 0) pulls P down by 5 % of the gap, and lambda is clipped at 0 once P < 0.
  const double down = pid.update(0.0);
  EXPECT_NEAR(pid.state().p_ema, p + 0.05 * (-1.0 - p), 1e-12);
  EXPECT_EQ(down, std::max(0.0, pid.state().p_ema));
}

TEST(PidLagrangian, DelayedDerivativeComparesWithTheSmoothedJcOfKUpdatesAgo) {
  for (const double alpha : {0.0, 0.6}) {
    PidConfig c = one_term(0.0, 1.0);
    c.delta_d_ema_alpha = alpha;
    c.d_delay_updates = 4;
    PidLagrangian pid(c);
    std::vector<double> smoothed{0.0};  // c_ema(0) = 0, then one per update
    for (int t = 1; t <= 20; ++t) {
      const double jc = 0.5 * t + (t % 3 == 0 ? 1.0 : 0.0);  // rising with bumps: D mostly > 0
      const double lambda = pid.update(jc);
      smoothed.push_back(alpha * smoothed.back() + (1 - alpha) * jc);
      // Until four updates are held, compare with the oldest held (the 0 before the first update).
      const double reference = smoothed[static_cast<std::size_t>(std::max(0, t - 4))];
      EXPECT_NEAR(lambda, std::max(0.0, smoothed.back() - reference), 1e-12) << "alpha " << alpha << " update " << t;
      EXPECT_NEAR(pid.state().previous_jc, smoothed.back(), 1e-12);
    }
  }
  // A falling smoothed Jc gives no D (positional form clips the derivative at 0).
  PidConfig c = one_term(0.0, 1.0);
  c.d_delay_updates = 2;
  PidLagrangian pid(c);
  pid.update(5.0);
  pid.update(4.0);
  EXPECT_EQ(pid.update(3.0), 0.0);
}

TEST(PidLagrangian, SmoothedStateRestoredMidSequenceContinuesIdentically) {
  for (const PidForm form : {PidForm::kPositional, PidForm::kIncremental}) {
    PidConfig c = gains(form);
    c.delta_p_ema_alpha = 0.9;
    c.delta_d_ema_alpha = 0.95;
    c.d_delay_updates = 5;
    PidLagrangian straight(c), first(c);
    Rng rng(4);
    std::vector<double> jc(40);
    for (auto& x : jc) x = rng.uniform(0.0, 3.0);
    for (int t = 0; t < 13; ++t) {
      straight.update(jc[static_cast<std::size_t>(t)]);
      first.update(jc[static_cast<std::size_t>(t)]);
    }
    PidLagrangian resumed(c);
    resumed.set_state(first.state());
    for (std::size_t t = 13; t < jc.size(); ++t) EXPECT_EQ(straight.update(jc[t]), resumed.update(jc[t])) << t;
    EXPECT_EQ(straight.state().d_history, resumed.state().d_history);
    EXPECT_EQ(straight.state().p_ema, resumed.state().p_ema);
  }
  // A history longer than the delay allows is refused.
  PidConfig c = gains(PidForm::kPositional);
  c.d_delay_updates = 2;
  PidLagrangian pid(c);
  PidState state = pid.state();
  state.d_history = {1.0, 2.0};
  EXPECT_THROW(pid.set_state(state), std::invalid_argument);
}

TEST(PidLagrangian, SmoothingSettingsAreValidated) {
  PasacConfig c;
  for (const double bad : {-0.1, 1.0, std::nan("")}) {
    c.pid.delta_p_ema_alpha = bad;
    EXPECT_THROW(c.validate(), std::invalid_argument) << bad;
    c.pid.delta_p_ema_alpha = 0.0;
    c.pid.delta_d_ema_alpha = bad;
    EXPECT_THROW(c.validate(), std::invalid_argument) << bad;
    c.pid.delta_d_ema_alpha = 0.0;
  }
  c.pid.d_delay_updates = 0;
  try {
    c.validate();
    ADD_FAILURE() << "accepted d_delay_updates = 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pid.d_delay_updates"), std::string::npos) << e.what();
  }
}

TEST(PidLagrangian, LambdaMaxClampsBothFormsAndLeavesTheIntegral) {
  for (const PidForm form : {PidForm::kPositional, PidForm::kIncremental}) {
    PidConfig c;
    c.kp = 0.5;
    c.ki = 0.1;
    c.kd = 0.0;
    c.cost_limit = 1.0;
    c.lambda_init = 0.0;
    c.form = form;
    PidConfig bounded = c;
    bounded.lambda_max = 2.0;
    PidLagrangian free(c), clamped(bounded);
    for (int t = 0; t < 40; ++t) {
      const double jc = t < 30 ? 4.0 : 0.0;
      const double unclamped = free.update(jc);
      const double lambda = clamped.update(jc);
      EXPECT_LE(lambda, 2.0) << pid_form_name(form) << " update " << t;
      if (form == PidForm::kPositional) {
        // The positional form's lambda is a function of the error and I alone: the bound cuts it, I is untouched.
        EXPECT_EQ(lambda, std::min(2.0, unclamped)) << "update " << t;
        EXPECT_EQ(clamped.state().integral, free.state().integral) << "update " << t;
      }
    }
    EXPECT_GT(free.state().integral, 0.0);
  }
  // The default bound leaves the sequence as it was.
  PidConfig c;
  c.kp = 0.3;
  c.ki = 0.05;
  PidLagrangian pid(c);
  EXPECT_EQ(c.lambda_max, std::numeric_limits<double>::infinity());
  EXPECT_NEAR(pid.update(11.0), 0.3 * 11 + 0.001 + 0.05 * 11 + 1e-7 * 11, 1e-12);
}

}  // namespace
}  // namespace lc::agent
