#include "episode_summary.hpp"

#include <fmt/format.h>

namespace lc {

void EpisodeSummary::add(const StepResult& r) {
  ++steps;
  return_sum += r.reward;
  cost_sum += r.cost;
  collided = collided || r.collided;
  if (r.lane_change_executed) ++lane_changes;
  speed_sum_mps += r.ego_speed_mps;
  if (r.terminated)
    end = "terminated";
  else if (r.truncated)
    end = "truncated";
}

std::string EpisodeSummary::line() const {
  return fmt::format("steps={} return={:.3f} cost={:.0f} collided={} lane_changes={} mean_speed_mps={:.2f} end={}",
                     steps, return_sum, cost_sum, collided ? "yes" : "no", lane_changes,
                     steps > 0 ? speed_sum_mps / static_cast<double>(steps) : 0.0, end);
}

void RolloutTotals::add(const EpisodeSummary& e) {
  ++episodes;
  steps += e.steps;
  return_sum += e.return_sum;
  if (e.collided) ++collisions;
  lane_changes += e.lane_changes;
}

std::string RolloutTotals::line(double wall_s) const {
  return fmt::format("total: episodes={} steps={} return={:.3f} collisions={} lane_changes={} steps_per_s={:.1f}",
                     episodes, steps, return_sum, collisions, lane_changes,
                     wall_s > 0 ? static_cast<double>(steps) / wall_s : 0.0);
}

}  // namespace lc
