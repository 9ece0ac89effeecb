#include "reset_params.hpp"

#include "training_density.hpp"

namespace lc::app {

namespace {

static_assert(agent::kMaxEgoLaneChangeMode == kMaxLaneChangeMode, "the agent and the protocol accept the same modes");

// The one builder: driving null for SUMO's driver (its lane-change mode and lag left at the protocol's defaults).
ResetParams reset_params(const TrainConfig& config, std::uint64_t seed, double density_veh_per_km,
                         const agent::DrivingSettings* driving, double jerk_weight) {
  ResetParams p;
  p.seed = seed;
  p.density_veh_per_km = density_veh_per_km;
  p.density_per_lane = config.env.density_per_lane;
  p.time_limit_s = config.env.time_limit_s;
  p.ego_driver = driving != nullptr ? EgoDriver::kAgent : EgoDriver::kSumo;
  if (driving != nullptr) {
    p.ego_lane_change_mode = driving->ego_lane_change_mode;
    p.accel_lag_alpha = driving->accel_lag_alpha;
  }
  p.jerk_weight = jerk_weight;
  return p;
}

}  // namespace

ResetParams training_reset_params(const TrainConfig& config, std::uint64_t seed) {
  const agent::DrivingSettings driving = driving_settings(config);
  return reset_params(config, seed,
                      training_density_veh_per_km(config.env.density_veh_per_km, config.env.density_spread_veh_per_km, seed),
                      &driving, config.env.jerk_weight);
}

ResetParams policy_reset_params(const TrainConfig& config, std::uint64_t seed, double density_veh_per_km,
                                const agent::Policy* policy) {
  return reset_params(config, seed, density_veh_per_km, policy != nullptr ? &policy->driving() : nullptr,
                      config.eval.jerk_weight);
}

}  // namespace lc::app
