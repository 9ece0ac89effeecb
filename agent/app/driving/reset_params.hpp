// The reset of every episode the agent drives or watches, built in one place from the config.
#pragma once

#include <cstdint>

#include "env_types.hpp"
#include "policy.hpp"
#include "run/train_config.hpp"

namespace lc::app {

// Training episode with env seed `seed`: the density of env.density_veh_per_km (drawn within its spread from the
// seed), the config's lane-change mode and actuator lag, r_jerk weighted by env.jerk_weight.
ResetParams training_reset_params(const TrainConfig& config, std::uint64_t seed);

// Evaluated or watched episode with env seed `seed` at density_veh_per_km: a policy drives with the lane-change mode
// and actuator lag of its training (policy null: SUMO's driver, with the defaults); r_jerk weighted by
// eval.jerk_weight, the same for every controller.
ResetParams policy_reset_params(const TrainConfig& config, std::uint64_t seed, double density_veh_per_km,
                                const agent::Policy* policy);

}  // namespace lc::app
