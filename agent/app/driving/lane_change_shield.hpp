// The lane-change shield (not part of the paper; settings in agent::ShieldSettings): a change is allowed only
// when the target lane's gaps and TTCs look safe. Pure logic on the 10-dim state.
#pragma once

#include <array>

#include "driving_settings.hpp"
#include "env_types.hpp"
#include "hybrid_policy.hpp"

namespace lc::app {

static_assert(agent::kAccelStateRow == kAEgo, "the agent's a_ego row must be the environment's");

// True when changing to the other lane now keeps both target-lane gaps and TTCs at or above the limits.
inline bool lane_change_is_safe(const std::array<double, kStateDim>& s, const agent::ShieldSettings& limits = {}) {
  const double v = s[kVEgo];
  if (s[kDR1] < limits.min_gap_m || s[kDF1] < limits.min_gap_m) return false;
  const double rear_closing = s[kVR1] - v;   // > 0: the new follower is faster
  const double front_closing = v - s[kVF1];  // > 0: the ego is faster than the new leader
  if (rear_closing > 0 && s[kDR1] / rear_closing < limits.min_ttc_s) return false;
  if (front_closing > 0 && s[kDF1] / front_closing < limits.min_ttc_s) return false;
  return true;
}

// lane_change_allowed as the policy sees it: the bridge's decision-step flag, and a safe gap when shielded.
inline bool shielded_lane_change_allowed(const StepResult& obs, const agent::ShieldSettings& shield) {
  return obs.lane_change_allowed && (!shield.enabled || lane_change_is_safe(obs.state, shield));
}

}  // namespace lc::app
