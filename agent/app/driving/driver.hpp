// One place where a policy drives, for agent train, eval, watch and probe: the lane-change mask (the bridge's
// lane_change_allowed and the lane-change shield), the action (a policy, deterministic or sampled, a learner's actor,
// or uniform random before learning starts), the acceleration cap of the longitudinal shield (after the actuator lag),
// and what the shields and SUMO did to it (interventions.hpp). The bridge requests stay with the callers.
#pragma once

#include <array>

#include "env_types.hpp"
#include "eval_shields.hpp"
#include "interventions.hpp"
#include "pasac_agent.hpp"
#include "policy.hpp"
#include "rng.hpp"

namespace lc::app {

// A raw 10-dim state, StateIndex order.
using State = std::array<double, kStateDim>;

// How an actor chooses.
enum class ActMode {
  kDeterministic,  // a_c = b + k tanh(mu), a_d = argmax (evaluation)
  kStochastic,     // sampled from the policy (training)
  kRandom,         // uniform over the action space (training, before learning starts)
};

// Something that chooses actions.
class Actor {
 public:
  virtual ~Actor() = default;
  // The action from state with lane changes masked unless allowed; steps_to_decision feeds the phase input.
  virtual agent::HybridAction act(const State& state, bool allowed, int steps_to_decision) = 0;
  // Whether the actor's deterministic choice with lane changes allowed is to change; draws no random numbers.
  virtual bool would_change(const State& state, int steps_to_decision) = 0;
};

// Acts with a Policy: deterministically, or sampled or uniform random with rng (uniform: a_c in [-9.8, 5.0), a_d
// drawn only where allowed).
class PolicyActor final : public Actor {
 public:
  // An actor over policy and rng (both outlive it).
  PolicyActor(agent::Policy& policy, ActMode mode, agent::Rng& rng) : policy_(&policy), rng_(&rng), mode_(mode) {}
  // Changes how it chooses.
  void set_mode(ActMode mode) { mode_ = mode; }
  agent::HybridAction act(const State& state, bool allowed, int steps_to_decision) override;
  bool would_change(const State& state, int steps_to_decision) override;

 private:
  agent::Policy* policy_;  // the actor network and its heads
  agent::Rng* rng_;        // noise of sampled and random actions
  ActMode mode_;           // how it chooses
};

// Acts with a learner's current actor and the learner's own action RNG (PasacAgent::act, ::random_action).
class LearnerActor final : public Actor {
 public:
  // An actor over agent (which outlives it).
  explicit LearnerActor(agent::PasacAgent& agent, ActMode mode = ActMode::kStochastic) : agent_(&agent), mode_(mode) {}
  // Changes how it chooses.
  void set_mode(ActMode mode) { mode_ = mode; }
  agent::HybridAction act(const State& state, bool allowed, int steps_to_decision) override;
  bool would_change(const State& state, int steps_to_decision) override;

 private:
  agent::PasacAgent* agent_;        // the learner
  ActMode mode_;                    // how it chooses
  agent::nn::MlpWorkspace<float> ws_;  // one-column activations of would_change (the learner's own stay untouched)
  agent::nn::Matrix<float> input_;  // its scaled input, (input_dim x 1)
};

// What the driver chose on one observation.
struct DrivenAction {
  bool bridge_allowed = false;   // the bridge's lane_change_allowed: the action is a lane-change decision
  bool allowed = false;          // and the lane-change shield let a change through: the mask of acting and targets
  int steps_to_decision = 0;     // env steps from the observation to the next decision step (0: this one)
  agent::HybridAction proposed;  // the actor's action: acceleration before the longitudinal shield, m/s^2
  Action sent;                   // what the bridge gets: the acceleration after the longitudinal shield, m/s^2
  bool masked_change = false;    // the lane-change shield withheld a change the actor's deterministic choice makes
};

// Drives with a set of shields and an actuator lag.
class PolicyDriver {
 public:
  // A driver with these shields for an ego with this actuator lag (in (0, 1]; 1: none).
  PolicyDriver(PolicyShields shields, double accel_lag_alpha) : shields_(shields), accel_lag_alpha_(accel_lag_alpha) {}

  // The lane-change mask of obs: the bridge's lane_change_allowed and, when enabled, the lane-change shield.
  bool lane_change_allowed(const StepResult& obs) const;
  // The acceleration sent for proposed_mps2 from state: capped by the longitudinal shield when enabled, m/s^2.
  double sent_accel_mps2(const State& state, double proposed_mps2) const;
  // The action from obs: the mask, the actor's choice under it, the cap; asks actor.would_change only where the
  // lane-change shield withheld a change the bridge offered.
  DrivenAction choose(const StepResult& obs, Actor& actor) const;
  // The shields it drives with.
  const PolicyShields& shields() const { return shields_; }

 private:
  PolicyShields shields_;   // lane-change and longitudinal shields
  double accel_lag_alpha_;  // the ego's actuator lag, in (0, 1]
};

// What the shields and SUMO did on one step: driven the driver's action (null for SUMO's driver: no shields), reply
// the bridge's step reply to it.
StepInterventions step_interventions(const DrivenAction* driven, const StepResult& reply);

}  // namespace lc::app
