// The decision phase of an observation for the agent's phase input (agent.phase_input): how many env steps
// remain until the next decision step, from the step reply's episode_step.
#pragma once

#include "env_types.hpp"
#include "pasac_config.hpp"

namespace lc::app {

static_assert(agent::kDecisionPeriodSteps == kDecisionPeriodSteps, "the agent's decision period must be the environment's");

// Env steps from obs to the next decision step, in [0, kDecisionPeriodSteps - 1]; 0 when the action taken from obs
// is a decision (the bridge's lane_change_allowed: every kDecisionPeriodSteps-th step from the reset).
inline int steps_to_decision(const StepResult& obs) {
  const int into_phase = obs.episode_step % kDecisionPeriodSteps;
  return into_phase == 0 ? 0 : kDecisionPeriodSteps - into_phase;
}

}  // namespace lc::app
