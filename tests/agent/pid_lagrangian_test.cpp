// PID Lagrangian sequences for both forms against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>

#include "pid_lagrangian.hpp"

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

}  // namespace
}  // namespace lc::agent
