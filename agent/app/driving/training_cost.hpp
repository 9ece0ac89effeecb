// The training cost of one step (docs/design_choices.md, "A cost that sees every crash"): the bridge's TTC cost,
// raised to 1 by a lane change into an unsafe gap (env.cut_in_cost), plus env.collision_cost on a collision, raised
// to the cost limit d on a collision (env.collision_violates_limit). With every key at its default it is the TTC cost
// plus env.collision_cost on a collision. Pure logic.
#pragma once

#include <algorithm>
#include <array>
#include <limits>

#include "env_types.hpp"
#include "run/train_config.hpp"

namespace lc::app {

// How the training cost counts a step.
struct CostRules {
  double collision_cost = 0.0;            // added on the step the ego collides on (env.collision_cost), cost units
  bool collision_violates_limit = false;  // a collision step costs at least cost_limit (env.collision_violates_limit)
  double cost_limit = 0.0;                // d, the allowed mean episode cost (pid.cost_limit), cost units
  bool cut_in_cost = false;               // an executed change into an unsafe gap costs at least 1 (env.cut_in_cost)
  double ttc_threshold_s = 2.7;           // a gap with 0 < TTC < this is unsafe (the env spec's ttc_threshold_s), s
};

// The rules of a config, with the TTC threshold of the bridge's env spec.
inline CostRules cost_rules(const TrainConfig& config, double ttc_threshold_s) {
  return {config.env.collision_cost, config.env.collision_violates_limit, config.agent.pid.cost_limit,
          config.env.cut_in_cost, ttc_threshold_s};
}

// Time to collision of a gap closing at closing_mps, s: gap / closing speed, infinite when not closing (<= 0).
inline double gap_ttc_s(double gap_m, double closing_mps) {
  return closing_mps > 0.0 ? gap_m / closing_mps : std::numeric_limits<double>::infinity();
}

// True when, in state s, the target lane's leader or follower is at a gap <= 0 or at 0 < TTC < ttc_threshold_s
// (leader closing at v_ego - v_F1, follower at v_R1 - v_ego).
inline bool target_gap_unsafe(const std::array<double, kStateDim>& s, double ttc_threshold_s) {
  if (s[kDF1] <= 0.0 || s[kDR1] <= 0.0) return true;
  const auto risky = [ttc_threshold_s](double ttc_s) { return ttc_s > 0.0 && ttc_s < ttc_threshold_s; };
  return risky(gap_ttc_s(s[kDF1], s[kVEgo] - s[kVF1])) || risky(gap_ttc_s(s[kDR1], s[kVR1] - s[kVEgo]));
}

// The training cost of the step from the observation `before` (the state the action was taken from) to `next`.
inline double training_step_cost(const CostRules& rules, const std::array<double, kStateDim>& before,
                                 const StepResult& next) {
  double cost = next.cost;
  if (rules.cut_in_cost && next.lane_change_executed && target_gap_unsafe(before, rules.ttc_threshold_s))
    cost = std::max(cost, 1.0);
  cost = cost + (next.collided ? rules.collision_cost : 0.0);
  if (rules.collision_violates_limit && next.collided) cost = std::max(cost, rules.cost_limit);
  return cost;
}

}  // namespace lc::app
