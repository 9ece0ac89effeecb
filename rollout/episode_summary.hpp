// Per-episode and total figures of a rollout (pure accumulation).
#pragma once

#include <string>

#include "env_types.hpp"

namespace lc {

// Accumulates one episode's steps.
struct EpisodeSummary {
  long steps = 0;            // steps taken
  double return_sum = 0.0;   // sum of rewards (all five terms)
  double cost_sum = 0.0;     // sum of per-step costs
  bool collided = false;     // the ego collided
  long lane_changes = 0;     // lane changes executed
  double speed_sum_mps = 0.0;  // sum of per-step ego speeds, m/s (mean = / steps)
  std::string end = "running";  // "terminated", "truncated" or "running"

  // Adds one step's result.
  void add(const StepResult& r);
  // One line: steps, return, cost, collision, lane changes, mean speed, how it ended.
  std::string line() const;
};

// Accumulates all episodes.
struct RolloutTotals {
  long episodes = 0;       // episodes finished
  long steps = 0;          // steps over all episodes
  double return_sum = 0.0; // sum of episode returns
  long collisions = 0;     // episodes with a collision
  long lane_changes = 0;   // lane changes executed
  // Adds one episode.
  void add(const EpisodeSummary& e);
  // One line with the totals and the rate steps/wall_s.
  std::string line(double wall_s) const;
};

}  // namespace lc
