// The longitudinal shield on hand-made states and, as a property, on a tiny car-following model.
#include <gtest/gtest.h>

#include <algorithm>

#include "driving/longitudinal_shield.hpp"

namespace lc::app {
namespace {

agent::LongitudinalShieldSettings on() {
  agent::LongitudinalShieldSettings s;
  s.enabled = true;
  return s;
}

// A state with a leader d_f0_m ahead at v_f0_mps, the ego at v_ego_mps and a_ego_mps2.
std::array<double, kStateDim> state(double d_f0_m, double v_f0_mps, double v_ego_mps, double a_ego_mps2 = 0.0) {
  std::array<double, kStateDim> s{};
  s[kDF0] = d_f0_m;
  s[kVF0] = v_f0_mps;
  s[kVEgo] = v_ego_mps;
  s[kAEgo] = a_ego_mps2;
  return s;
}

TEST(LongitudinalShield, LeavesTheCommandAloneFarFromTheBound) {
  EXPECT_EQ(shielded_accel_mps2(state(5, 5, 15), 3.0, {}, 1.0), 3.0) << "off";
  EXPECT_EQ(shielded_accel_mps2(state(200, 15, 15), 5.0, on(), 1.0), 5.0) << "no leader (missing-vehicle rule)";
  EXPECT_EQ(shielded_accel_mps2(state(10, 16, 15), 5.0, on(), 1.0), 5.0) << "leader faster, 8 m of room";
  // Closing at 2 m/s with 42 m of room: the bound is 13 + sqrt(42) = 19.5 m/s.
  EXPECT_EQ(shielded_accel_mps2(state(44, 13, 15), 5.0, on(), 1.0), 5.0);
}

TEST(LongitudinalShield, CapsAtTheSpeedBound) {
  // Leader at 11 m/s, 8 - 2 = 6 m of room: bound 11 + sqrt(2 * 0.5 * 6) = 13.449 m/s; the ego at 15 must lose
  // 1.551 m/s in one step.
  const auto s = state(8, 11, 15);
  const double bound = 11.0 + std::sqrt(6.0);
  EXPECT_NEAR(shield_speed_bound_mps(s, on()), bound, 1e-12);
  EXPECT_NEAR(shielded_accel_mps2(s, 4.0, on(), 1.0), std::max(kAccelMinMps2, (bound - 15.0) / kStepLengthS), 1e-12);
  // Just under the bound: a small cap, and a lower command is kept.
  const auto near = state(8, 11, 13.4);
  EXPECT_NEAR(shielded_accel_mps2(near, 4.0, on(), 1.0), (bound - 13.4) / kStepLengthS, 1e-12);
  EXPECT_EQ(shielded_accel_mps2(near, -0.3, on(), 1.0), -0.3);
  // The planned braking is the configured one: a harder one allows more speed.
  agent::LongitudinalShieldSettings hard = on();
  hard.brake_mps2 = 3.0;
  EXPECT_NEAR(shield_speed_bound_mps(s, hard), 11.0 + 6.0, 1e-12);
  // At or inside the kept gap: the leader's speed, so a stopped leader stops the ego.
  EXPECT_EQ(shield_speed_bound_mps(state(2, 10, 11), on()), 10.0);
  EXPECT_EQ(shielded_accel_mps2(state(1, 0, 0.5), 1.0, on(), 1.0), -5.0);
}

TEST(LongitudinalShield, InvertsTheActuatorLag) {
  // With a lag the capped command executes as exactly the bound's acceleration (when within the range).
  const auto s = state(12, 12, 15.3, 0.5);  // bound 12 + sqrt(10) = 15.162: executed cap -1.377 m/s^2
  const double executed_cap = (12.0 + std::sqrt(10.0) - 15.3) / kStepLengthS;
  for (const double alpha : {0.9, 0.5, 0.3}) {
    const double cmd = shielded_accel_mps2(s, 2.0, on(), alpha);
    EXPECT_NEAR(0.5 + alpha * (cmd - 0.5), executed_cap, 1e-9) << alpha;
  }
  // A cap below the lowest command is the lowest command.
  EXPECT_EQ(shielded_accel_mps2(state(4, 5, 15, 3.0), 5.0, on(), 0.1), kAccelMinMps2);
}

// Point-mass car following, 0.1 s steps: a leader at speed v_lead that brakes at lead_brake after 3 s, an ego
// that always commands +5 m/s^2 through the shield and a first-order lag. Returns the least bumper gap, m.
double least_gap_m(double gap_m, double v_lead_mps, double v_ego_mps, double lead_brake_mps2, double alpha) {
  double a_ego = 0.0, least = gap_m;
  for (int step = 0; step < 600; ++step) {
    const double lead_accel = step >= 30 && v_lead_mps > 0 ? -lead_brake_mps2 : 0.0;
    const double cmd = std::clamp(shielded_accel_mps2(state(gap_m, v_lead_mps, v_ego_mps, a_ego), 5.0, on(), alpha),
                                  kAccelMinMps2, kAccelMaxMps2);
    a_ego = alpha == 1.0 ? cmd : a_ego + alpha * (cmd - a_ego);
    const double v_next = std::max(0.0, v_ego_mps + a_ego * kStepLengthS);
    const double lead_next = std::max(0.0, v_lead_mps + lead_accel * kStepLengthS);
    gap_m += 0.5 * (lead_next + v_lead_mps) * kStepLengthS - 0.5 * (v_next + v_ego_mps) * kStepLengthS;
    v_ego_mps = v_next;
    v_lead_mps = lead_next;
    least = std::min(least, gap_m);
  }
  return least;
}

TEST(LongitudinalShield, AnEgoThatAlwaysAcceleratesNeverHitsItsLeader) {
  for (const double alpha : {1.0, 0.5, 0.3})
    for (const double lead_brake : {0.0, 1.0, 3.0, 4.5, 9.0}) {
      for (const double closing : {2.0, 6.0}) {
        const double least = least_gap_m(40.0, 10.0, 10.0 + closing, lead_brake, alpha);
        EXPECT_GT(least, 0.0) << "alpha " << alpha << ", leader braking " << lead_brake << ", closing " << closing;
      }
    }
  // Without the shield the same ego runs into its leader.
  double gap = 40.0, v = 12.0;
  for (int step = 0; step < 100 && gap > 0; ++step) {
    gap -= (v - 10.0) * kStepLengthS;
    v += 5.0 * kStepLengthS;
  }
  EXPECT_LE(gap, 0.0);
}

}  // namespace
}  // namespace lc::app
