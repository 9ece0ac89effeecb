// The evaluation metrics of the paper's tables (docs/design_choices.md, Evaluation), accumulated step by step. Pure logic.
#pragma once

#include <cstdint>
#include <string>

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
};

// Accumulates docs/design_choices.md, Evaluation's metrics over episodes: call begin_episode with the reset result,
// then add_step with every step result.
class EvalAccumulator {
 public:
  EvalAccumulator(double density_veh_per_km, std::string controller);
  // Starts an episode from the observation the reset returned.
  void begin_episode(const StepResult& reset_result);
  // Adds one step; the episode ends when the step is terminated or truncated.
  void add_step(const StepResult& step_result);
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
  double prev_accel_mps2_ = 0.0;  // a_{t-1}
  bool episode_collided_ = false;
};

}  // namespace lc
