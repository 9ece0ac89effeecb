// Reset validation: every reset parameter SUMO could not serve is refused before SUMO sees it.
// Pure (no TraCI): the ranges follow from the protocol and the episode layout.
#pragma once

#include <string>

#include "env_types.hpp"
#include "episode_layout.hpp"

namespace lc {

// Protocol bounds of a reset (PROTOCOL.md); the layout may narrow the density further.
inline constexpr double kMaxDensityVehPerKm = 200.0;  // highest density_veh_per_km the protocol accepts, veh/km

// The accepted densities for one density_per_lane setting: [0, high_veh_per_km] or [0, high_veh_per_km).
struct DensityRange {
  double high_veh_per_km = 0.0;  // upper end, veh/km
  bool high_included = true;     // true: the upper end itself is accepted
  int max_vehicles_per_lane = 0; // most vehicles one lane holds at reset
  // The range as text, e.g. "[0, 117.5)".
  std::string text() const;
};

// The densities that fit the layout (and the protocol's 200 veh/km) for density_per_lane.
DensityRange density_range(bool density_per_lane, const LayoutConfig& config);

// Throws EnvError("bad_request") naming the field, its value and the accepted range when a parameter
// cannot be served: density non-finite, outside [0, 200] or too dense for the layout; time_limit_s not
// a finite number > 0; ego_lane_change_mode outside [0, 4095]; accel_lag_alpha not in (0, 1]; jerk_weight not
// a finite number >= 0. Seeds (any uint64) and both ego drivers are always served.
void validate_reset_params(const ResetParams& params, const LayoutConfig& config);

}  // namespace lc
