// The evaluation metrics of the paper's tables (docs/design_choices.md, Evaluation), accumulated step by step. Pure logic.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "driving/interventions.hpp"
#include "env_types.hpp"

namespace lc {

// One row of eval.csv: the metrics of one controller at one density over all its episodes.
struct EvalRow {
  double density_veh_per_km = 0.0;  // traffic density of the episodes, veh/km
  std::string controller;           // e.g. "pasac", "pasac_pidlag", "sumo"
  std::int64_t episodes = 0;        // finished episodes
  std::int64_t steps = 0;           // env steps over all episodes
  double avg_reward = 0.0;          // mean per-step reward, all five terms
  double collision_rate = 0.0;      // episodes with an ego collision / episodes
  double avg_accel_mps2 = 0.0;      // mean per-step executed ego acceleration (signed), m/s^2
  double avg_speed_mps = 0.0;       // mean per-step ego speed, m/s
  double avg_jerk_mps3 = 0.0;       // mean per-step |a_t - a_{t-1}| / 0.1 s, m/s^3
  std::int64_t lane_changes = 0;    // lane changes executed over all episodes
  double avg_cost = 0.0;            // mean episode TTC cost (the bridge's), cost units
  double avg_constraint_cost = 0.0;  // mean episode cost as training counts it (driving/training_cost.hpp)
  double cost_limit = std::numeric_limits<double>::quiet_NaN();  // d of a policy trained against a cost; NaN else
                                                                 // (set by the evaluator, not accumulated)
  double shield_capped_frac = 0.0;  // steps the longitudinal shield lowered the command on / steps
  double shield_cut_mean_mps2 = 0.0;  // mean (proposed - sent) over those steps, m/s^2 (0 when none)
  std::int64_t lane_changes_refused = 0;  // commanded lane changes SUMO did not execute, over all episodes
  std::int64_t lane_changes_masked = 0;   // changes the actor chose that the lane-change shield withheld, in total
};

// Accumulates docs/design_choices.md, Evaluation's metrics over episodes: call begin_episode with the reset result,
// then add_step with every step result.
class EvalAccumulator {
 public:
  EvalAccumulator(double density_veh_per_km, std::string controller);
  // Starts an episode from the observation the reset returned.
  void begin_episode(const StepResult& reset_result);
  // Adds one step with its cost as training counts it and what the shields and SUMO did on it; the episode ends
  // when the step is terminated or truncated.
  void add_step(const StepResult& step_result, double constraint_cost, const app::StepInterventions& interventions);
  // Adds another accumulator's episodes and steps (same density and controller; episodes run elsewhere).
  void merge(const EvalAccumulator& other);
  // The metrics so far (episodes counts finished episodes only; steps of an unfinished one count too).
  EvalRow row() const;

 private:
  EvalRow base_;                  // density, controller
  std::int64_t episodes_ = 0;     // finished episodes
  std::int64_t collided_episodes_ = 0;
  std::int64_t steps_ = 0;
  std::int64_t lane_changes_ = 0;
  double reward_sum_ = 0.0;
  double accel_sum_mps2_ = 0.0;
  double speed_sum_mps_ = 0.0;
  double jerk_sum_mps3_ = 0.0;
  double cost_sum_ = 0.0;             // TTC cost over all steps
  double constraint_cost_sum_ = 0.0;  // training-definition cost over all steps
  app::InterventionCounts interventions_;  // over all steps
  double prev_accel_mps2_ = 0.0;  // a_{t-1}
  bool episode_collided_ = false;
};

}  // namespace lc
