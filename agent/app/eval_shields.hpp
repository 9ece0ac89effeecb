// The shields a policy acts with in evaluation, and in agent probe, which repeats evaluation's actions: its training
// ones; eval.lane_change_shield gives a policy without one the default lane-change shield, and
// eval.longitudinal_shield the config's longitudinal one (agent.longitudinal_shield_gap_m and _brake_mps2).
#pragma once

#include "policy.hpp"
#include "train_config.hpp"

namespace lc::app {

// The shields one policy acts with.
struct PolicyShields {
  agent::ShieldSettings lane_change;               // applied to lane_change_allowed
  agent::LongitudinalShieldSettings longitudinal;  // applied to the commanded acceleration
};

// The shields policy acts with under config's [eval] keys.
inline PolicyShields eval_shields(const TrainConfig& config, const agent::Policy& policy) {
  PolicyShields s{policy.shield(), policy.driving().longitudinal_shield};
  if (config.eval.lane_change_shield && !s.lane_change.enabled) {
    s.lane_change = agent::ShieldSettings{};
    s.lane_change.enabled = true;
  }
  if (config.eval.longitudinal_shield && !s.longitudinal.enabled) {
    s.longitudinal = config.agent.longitudinal_shield;
    s.longitudinal.enabled = true;
  }
  return s;
}

}  // namespace lc::app
