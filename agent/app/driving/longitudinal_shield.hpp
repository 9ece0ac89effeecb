// The longitudinal shield (not part of the paper; settings in agent::LongitudinalShieldSettings): a cap on the
// commanded acceleration that keeps the ego's speed under the speed from which a constant braking ends at its
// leader's speed min_gap_m behind it. Pure logic on the 10-dim state.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include "driving_settings.hpp"
#include "env_types.hpp"

namespace lc::app {

// The highest ego speed, m/s, from which braking at limits.brake_mps2 matches the leader's (constant) speed with
// limits.min_gap_m left: v_F0 + sqrt(2 brake (d_F0 - min_gap_m)); the leader's speed once the gap is at or under
// min_gap_m. A missing leader (d_F0 200 m at the ego's speed) gives a bound far above the ego's speed.
inline double shield_speed_bound_mps(const std::array<double, kStateDim>& s,
                                     const agent::LongitudinalShieldSettings& limits) {
  const double leader_mps = std::max(0.0, s[kVF0]);
  const double room_m = s[kDF0] - limits.min_gap_m;
  return room_m > 0.0 ? leader_mps + std::sqrt(2.0 * limits.brake_mps2 * room_m) : leader_mps;
}

// The command to send instead of accel_mps2, m/s^2: at most the command whose executed acceleration after the
// actuator lag, a_ego + lag_alpha (cmd - a_ego), takes the ego to the speed bound (above) in one step, never
// below the lowest command; accel_mps2 itself when that is lower or the shield is off.
inline double shielded_accel_mps2(const std::array<double, kStateDim>& s, double accel_mps2,
                                  const agent::LongitudinalShieldSettings& limits, double lag_alpha) {
  if (!limits.enabled) return accel_mps2;
  const double executed_cap = (shield_speed_bound_mps(s, limits) - s[kVEgo]) / kStepLengthS;
  if (executed_cap >= kAccelMaxMps2) return accel_mps2;
  const double a_ego = s[kAEgo];
  const double cap = lag_alpha == agent::kNoAccelLag ? executed_cap : a_ego + (executed_cap - a_ego) / lag_alpha;
  return std::min(accel_mps2, std::clamp(cap, kAccelMinMps2, kAccelMaxMps2));
}

}  // namespace lc::app
