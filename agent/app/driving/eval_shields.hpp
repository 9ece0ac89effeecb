// The shields a policy acts with: in evaluation, and in agent probe, which repeats evaluation's actions, its training
// ones under the [eval] keys (eval.lane_change_shield gives a policy without one the default lane-change shield;
// eval.longitudinal_shield "policy" keeps the policy's own longitudinal shield, "on" gives a policy without one the
// config's, shield.longitudinal_gap_m and _brake_mps2, "off" takes every policy's away); agent watch acts with
// the training ones alone.
#pragma once

#include "policy.hpp"
#include "run/train_config.hpp"

namespace lc::app {

// The shields one policy acts with.
struct PolicyShields {
  agent::ShieldSettings lane_change;               // applied to lane_change_allowed
  agent::LongitudinalShieldSettings longitudinal;  // applied to the commanded acceleration
};

// The shields policy was trained with.
inline PolicyShields own_shields(const agent::Policy& policy) {
  return {policy.shield(), policy.driving().longitudinal_shield};
}

// The shields policy acts with under config's [eval] keys.
inline PolicyShields eval_shields(const TrainConfig& config, const agent::Policy& policy) {
  PolicyShields s = own_shields(policy);
  if (config.eval.lane_change_shield && !s.lane_change.enabled) {
    s.lane_change = agent::ShieldSettings{};
    s.lane_change.enabled = true;
  }
  switch (config.eval.longitudinal_shield) {
    case EvalLongitudinalShield::kPolicy:
      break;
    case EvalLongitudinalShield::kOn:
      if (!s.longitudinal.enabled) {
        s.longitudinal = config.shield.longitudinal;
        s.longitudinal.enabled = true;
      }
      break;
    case EvalLongitudinalShield::kOff:
      s.longitudinal.enabled = false;
      break;
  }
  return s;
}

}  // namespace lc::app
