// A lane-change shield for evaluation studies (not part of the paper): a change is allowed only when the
// target lane's gaps look safe. Pure logic on the 10-dim state.
#pragma once

#include <array>

#include "env_types.hpp"

namespace lc::app {

// Thresholds of the shield.
struct ShieldLimits {
  double min_gap_m = 10.0;  // minimum front and rear bumper gap on the target lane, m
  double min_ttc_s = 2.7;   // minimum TTC to the target lane's rear vehicle (and to its front one), s
};

// True when changing to the other lane now keeps both target-lane gaps and TTCs above the limits.
inline bool lane_change_is_safe(const std::array<double, kStateDim>& s, const ShieldLimits& limits = {}) {
  const double v = s[kVEgo];
  if (s[kDR1] < limits.min_gap_m || s[kDF1] < limits.min_gap_m) return false;
  const double rear_closing = s[kVR1] - v;   // > 0: the new follower is faster
  const double front_closing = v - s[kVF1];  // > 0: the ego is faster than the new leader
  if (rear_closing > 0 && s[kDR1] / rear_closing < limits.min_ttc_s) return false;
  if (front_closing > 0 && s[kDF1] / front_closing < limits.min_ttc_s) return false;
  return true;
}

}  // namespace lc::app
