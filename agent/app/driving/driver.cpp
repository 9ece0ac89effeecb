#include "driver.hpp"

#include <algorithm>

#include "decision_phase.hpp"
#include "lane_change_shield.hpp"
#include "longitudinal_shield.hpp"

namespace lc::app {

agent::HybridAction PolicyActor::act(const State& state, bool allowed, int steps_to_decision) {
  if (mode_ == ActMode::kRandom) {
    agent::HybridAction a;
    a.accel_mps2 = rng_->uniform(kAccelMinMps2, kAccelMaxMps2);
    a.lane_change = allowed && rng_->below(2) == 1 ? 1 : 0;
    return a;
  }
  return policy_->act(state, allowed, mode_ == ActMode::kDeterministic, *rng_, steps_to_decision);
}

bool PolicyActor::would_change(const State& state, int steps_to_decision) {
  return policy_->read(state, true, steps_to_decision).deterministic.lane_change == kChangeLane;
}

agent::HybridAction LearnerActor::act(const State& state, bool allowed, int steps_to_decision) {
  if (mode_ == ActMode::kRandom) return agent_->random_action(allowed);
  return agent_->act(state, allowed, mode_ == ActMode::kDeterministic, steps_to_decision);
}

bool LearnerActor::would_change(const State& state, int steps_to_decision) {
  agent::Rng unused_rng(0);  // deterministic acting draws nothing
  const auto& learner = agent_->learner();
  return agent::act_with_actor(learner.actor, ws_, input_, agent_->normalizer(), learner.heads(), state, true, true,
                               unused_rng, steps_to_decision)
             .lane_change == kChangeLane;
}

bool PolicyDriver::lane_change_allowed(const StepResult& obs) const {
  return shielded_lane_change_allowed(obs, shields_.lane_change);
}

double PolicyDriver::sent_accel_mps2(const State& state, double proposed_mps2) const {
  return shielded_accel_mps2(state, proposed_mps2, shields_.longitudinal, accel_lag_alpha_);
}

DrivenAction PolicyDriver::choose(const StepResult& obs, Actor& actor) const {
  DrivenAction d;
  d.bridge_allowed = obs.lane_change_allowed;
  d.allowed = lane_change_allowed(obs);
  d.steps_to_decision = steps_to_decision(obs);
  d.proposed = actor.act(obs.state, d.allowed, d.steps_to_decision);
  d.sent = {sent_accel_mps2(obs.state, d.proposed.accel_mps2), d.proposed.lane_change};
  d.masked_change = d.bridge_allowed && !d.allowed && actor.would_change(obs.state, d.steps_to_decision);
  return d;
}

StepInterventions step_interventions(const DrivenAction* driven, const StepResult& reply) {
  StepInterventions s;
  s.refused = reply.lane_change_commanded == kChangeLane && !reply.lane_change_executed;
  if (driven == nullptr) return s;
  // As the bridge sees them: both clipped to the acceleration range.
  const double cut_mps2 = std::clamp(driven->proposed.accel_mps2, kAccelMinMps2, kAccelMaxMps2) -
                          std::clamp(driven->sent.accel_mps2, kAccelMinMps2, kAccelMaxMps2);
  s.capped = cut_mps2 > 0.0;
  s.cut_mps2 = s.capped ? cut_mps2 : 0.0;
  s.masked = driven->masked_change;
  return s;
}

}  // namespace lc::app
