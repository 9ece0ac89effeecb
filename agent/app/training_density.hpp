// The traffic density of a training episode (env.density_spread_veh_per_km): fixed, as the paper, or drawn
// uniformly around env.density_veh_per_km from the episode's seed, so a resumed run sees the same densities.
#pragma once

#include <cstdint>

#include "rng.hpp"

namespace lc::app {

// Density of the training episode with this seed, veh/km: center_veh_per_km when spread_veh_per_km is 0, else
// uniform in [center - spread, center + spread), the same for the same seed on every platform.
inline double training_density_veh_per_km(double center_veh_per_km, double spread_veh_per_km, std::uint64_t episode_seed) {
  if (spread_veh_per_km == 0.0) return center_veh_per_km;
  // A generator of its own (not the run's), salted so that the draw is unrelated to the bridge's use of the seed.
  agent::Rng rng(episode_seed ^ 0xD3A5'17E0'5B1C'9F27ULL);
  return rng.uniform(center_veh_per_km - spread_veh_per_km, center_veh_per_km + spread_veh_per_km);
}

}  // namespace lc::app
