#include "eval_metrics.hpp"

#include <cmath>
#include <utility>

namespace lc {

EvalAccumulator::EvalAccumulator(double density_veh_per_km, std::string controller) {
  base_.density_veh_per_km = density_veh_per_km;
  base_.controller = std::move(controller);
}

void EvalAccumulator::begin_episode(const StepResult& reset_result) {
  prev_accel_mps2_ = reset_result.state[kAEgo];
  episode_collided_ = false;
}

void EvalAccumulator::add_step(const StepResult& r, double constraint_cost, const app::StepInterventions& interventions) {
  ++steps_;
  cost_sum_ += r.cost;
  constraint_cost_sum_ += constraint_cost;
  interventions_.add(interventions);
  reward_sum_ += r.reward;
  const double accel = r.accel_executed_mps2;
  accel_sum_mps2_ += accel;
  speed_sum_mps_ += r.ego_speed_mps;
  jerk_sum_mps3_ += std::abs(accel - prev_accel_mps2_) / kStepLengthS;
  prev_accel_mps2_ = accel;
  if (r.lane_change_executed) ++lane_changes_;
  if (r.collided) episode_collided_ = true;
  if (r.terminated || r.truncated) {
    ++episodes_;
    if (episode_collided_) ++collided_episodes_;
    episode_collided_ = false;
  }
}

void EvalAccumulator::merge(const EvalAccumulator& o) {
  episodes_ += o.episodes_;
  collided_episodes_ += o.collided_episodes_;
  steps_ += o.steps_;
  lane_changes_ += o.lane_changes_;
  reward_sum_ += o.reward_sum_;
  accel_sum_mps2_ += o.accel_sum_mps2_;
  speed_sum_mps_ += o.speed_sum_mps_;
  jerk_sum_mps3_ += o.jerk_sum_mps3_;
  cost_sum_ += o.cost_sum_;
  constraint_cost_sum_ += o.constraint_cost_sum_;
  interventions_.merge(o.interventions_);
}

EvalRow EvalAccumulator::row() const {
  EvalRow out = base_;
  out.episodes = episodes_;
  out.steps = steps_;
  out.lane_changes = lane_changes_;
  const double n = steps_ > 0 ? static_cast<double>(steps_) : 1.0;
  out.avg_reward = reward_sum_ / n;
  out.avg_accel_mps2 = accel_sum_mps2_ / n;
  out.avg_speed_mps = speed_sum_mps_ / n;
  out.avg_jerk_mps3 = jerk_sum_mps3_ / n;
  out.collision_rate = episodes_ > 0 ? static_cast<double>(collided_episodes_) / static_cast<double>(episodes_) : 0.0;
  const double episodes = episodes_ > 0 ? static_cast<double>(episodes_) : 1.0;
  out.avg_cost = cost_sum_ / episodes;
  out.avg_constraint_cost = constraint_cost_sum_ / episodes;
  out.shield_capped_frac = interventions_.shield_capped_fraction();
  out.shield_cut_mean_mps2 = interventions_.shield_cut_mean_mps2();
  out.lane_changes_refused = interventions_.lane_changes_refused;
  out.lane_changes_masked = interventions_.lane_changes_masked;
  return out;
}

}  // namespace lc
