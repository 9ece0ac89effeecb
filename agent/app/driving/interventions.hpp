// What stood between a controller's actions and the road, counted step by step: the longitudinal shield's caps, the
// lane-change shield's masks of changes the actor would have made, and SUMO's refusals of commanded changes (lane-change
// mode 512). Pure logic.
#pragma once

#include <cstdint>

namespace lc::app {

// What happened to the actions of one step.
struct StepInterventions {
  bool capped = false;    // the longitudinal shield lowered the acceleration command
  double cut_mps2 = 0.0;  // proposed - sent acceleration, m/s^2 (> 0 when capped, else 0)
  bool refused = false;   // a lane change was commanded and SUMO did not execute it on this step
  bool masked = false;    // the lane-change shield withheld a change the actor's deterministic choice would make
};

// Interventions summed over steps (an episode, or every episode of a row of eval.csv).
struct InterventionCounts {
  std::int64_t steps = 0;                 // steps counted
  std::int64_t shield_capped_steps = 0;   // steps the longitudinal shield lowered the command on
  double shield_cut_sum_mps2 = 0.0;       // sum of (proposed - sent) over those steps, m/s^2
  std::int64_t lane_changes_refused = 0;  // decision steps with a commanded change SUMO did not execute
  std::int64_t lane_changes_masked = 0;   // decision steps the lane-change shield withheld a change the actor chose

  // Counts one step.
  void add(const StepInterventions& s) {
    ++steps;
    if (s.capped) {
      ++shield_capped_steps;
      shield_cut_sum_mps2 += s.cut_mps2;
    }
    if (s.refused) ++lane_changes_refused;
    if (s.masked) ++lane_changes_masked;
  }
  // Adds the counts of other steps.
  void merge(const InterventionCounts& o) {
    steps += o.steps;
    shield_capped_steps += o.shield_capped_steps;
    shield_cut_sum_mps2 += o.shield_cut_sum_mps2;
    lane_changes_refused += o.lane_changes_refused;
    lane_changes_masked += o.lane_changes_masked;
  }
  // Mean cut over the capped steps, m/s^2 (0 when none was capped).
  double shield_cut_mean_mps2() const {
    return shield_capped_steps > 0 ? shield_cut_sum_mps2 / static_cast<double>(shield_capped_steps) : 0.0;
  }
  // Capped steps / steps (0 when no step was counted).
  double shield_capped_fraction() const {
    return steps > 0 ? static_cast<double>(shield_capped_steps) / static_cast<double>(steps) : 0.0;
  }
};

}  // namespace lc::app
