// The actuator lag a_t = a_{t-1} + alpha (a_cmd - a_{t-1}): identity at alpha 1, the step's fraction otherwise.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "actuator.hpp"
#include "env_types.hpp"

namespace lc {
namespace {

TEST(LaggedAccel, AlphaOneIsTheCommandBitForBit) {
  // Pairs where a_{t-1} + 1 (a - a_{t-1}) rounds away from a: alpha 1 must still return a itself.
  const double cases[][2] = {{-4.18, 3.4}, {4.44, -7.41}, {-2.55, 3.89}, {-9.8, 5.0}, {0.0, -0.0}, {2.5, 2.5}};
  for (const auto& c : cases) {
    const double out = lagged_accel(c[0], c[1], 1.0);
    EXPECT_EQ(out, c[1]) << "prev " << c[0];
    EXPECT_EQ(std::signbit(out), std::signbit(c[1])) << "prev " << c[0];
  }
  const double prev = -4.18, cmd = 3.4;  // a pair the plain formula gets wrong
  EXPECT_NE(prev + 1.0 * (cmd - prev), cmd) << "the plain formula is off in the last bit here";
}

TEST(LaggedAccel, AlphaHalfHalvesTheStep) {
  EXPECT_DOUBLE_EQ(lagged_accel(0.0, 3.0, 0.5), 1.5);
  EXPECT_DOUBLE_EQ(lagged_accel(2.0, -4.0, 0.5), -1.0);
  EXPECT_DOUBLE_EQ(lagged_accel(-9.8, 5.0, 0.5), -2.4);
  EXPECT_EQ(lagged_accel(1.25, 1.25, 0.5), 1.25) << "no step, no change";
}

TEST(LaggedAccel, AStepCommandApproachesItGeometrically) {
  // alpha 0.1 from rest: 0.3, 0.57, 0.813, ... = 3 (1 - 0.9^k).
  double a = 0.0;
  for (int k = 1; k <= 30; ++k) {
    a = lagged_accel(a, 3.0, 0.1);
    EXPECT_NEAR(a, 3.0 * (1.0 - std::pow(0.9, k)), 1e-12) << "step " << k;
  }
  EXPECT_NEAR(lagged_accel(0.0, 3.0, 0.1), 0.3, 1e-15);
  EXPECT_NEAR(lagged_accel(0.3, 3.0, 0.1), 0.57, 1e-15);
}

TEST(LaggedAccel, StaysBetweenThePreviousAndTheCommandedAcceleration) {
  const double bounds[] = {kAccelMinMps2, -1.0, 0.0, 0.7, kAccelMaxMps2};
  for (double prev : bounds)
    for (double cmd : bounds)
      for (double alpha : {1e-300, 0.01, 0.1, 0.5, 0.999, 1.0}) {
        const double a = lagged_accel(prev, cmd, alpha);
        EXPECT_GE(a, std::min(prev, cmd)) << prev << " -> " << cmd << " alpha " << alpha;
        EXPECT_LE(a, std::max(prev, cmd)) << prev << " -> " << cmd << " alpha " << alpha;
        EXPECT_GE(a, kAccelMinMps2);
        EXPECT_LE(a, kAccelMaxMps2);
      }
}

TEST(LaggedAccel, RefusesAlphaOutside0To1AndNonFiniteAccelerations) {
  const double inf = std::numeric_limits<double>::infinity();
  for (double alpha : {0.0, -0.0, -0.5, 1.0000001, 2.0, inf, -inf, std::nan("")}) {
    EXPECT_FALSE(valid_lag_alpha(alpha)) << alpha;
    EXPECT_THROW(lagged_accel(0.0, 1.0, alpha), std::invalid_argument) << alpha;
  }
  for (double alpha : {std::numeric_limits<double>::denorm_min(), 0.1, 1.0}) EXPECT_TRUE(valid_lag_alpha(alpha));
  EXPECT_THROW(lagged_accel(std::nan(""), 1.0, 0.5), std::invalid_argument);
  EXPECT_THROW(lagged_accel(0.0, inf, 0.5), std::invalid_argument);
}

}  // namespace
}  // namespace lc
