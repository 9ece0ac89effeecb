#include "reset_validation.hpp"

#include <cmath>
#include <cstdio>

#include "actuator.hpp"

namespace lc {
namespace {

std::string number_text(double value) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", value);
  return buf;
}

}  // namespace

std::string DensityRange::text() const {
  return "[0, " + number_text(high_veh_per_km) + (high_included ? "]" : ")");
}

DensityRange density_range(bool density_per_lane, const LayoutConfig& config) {
  DensityRange range;
  range.max_vehicles_per_lane = max_vehicles_per_lane(config);
  const double road_km = config.road_length_m / 1000.0;
  // traffic_count rounds density * road_km to the nearest count: n fits while that product is < n + 0.5.
  const int max_count = density_per_lane ? range.max_vehicles_per_lane : range.max_vehicles_per_lane * config.lanes;
  const double fit_limit = (max_count + 0.5) / road_km;
  if (fit_limit > kMaxDensityVehPerKm) {
    range.high_veh_per_km = kMaxDensityVehPerKm;
    range.high_included = true;
  } else {
    range.high_veh_per_km = fit_limit;
    range.high_included = false;
  }
  return range;
}

void validate_reset_params(const ResetParams& params, const LayoutConfig& config) {
  const double density = params.density_veh_per_km;
  const DensityRange range = density_range(params.density_per_lane, config);
  const bool in_range = std::isfinite(density) && density >= 0.0 &&
                        (range.high_included ? density <= range.high_veh_per_km : density < range.high_veh_per_km);
  if (!in_range) {
    std::string why = "reset: density_veh_per_km " + number_text(density) + " is outside the accepted range " +
                      range.text() + " veh/km for density_per_lane=" + (params.density_per_lane ? "true" : "false");
    if (std::isfinite(density) && density >= range.high_veh_per_km && density <= kMaxDensityVehPerKm)
      why += " (at most " + std::to_string(range.max_vehicles_per_lane) + " vehicles per lane fit on the free " +
             number_text(free_road_length_m(config)) + " m of a lane at reset, " + number_text(config.min_spacing_m) +
             " m apart)";
    throw EnvError("bad_request", why);
  }
  if (!std::isfinite(params.time_limit_s) || params.time_limit_s <= 0.0)
    throw EnvError("bad_request", "reset: time_limit_s " + number_text(params.time_limit_s) +
                                      " is outside the accepted range: a finite number > 0 (s)");
  if (params.ego_lane_change_mode < 0 || params.ego_lane_change_mode > kMaxLaneChangeMode)
    throw EnvError("bad_request", "reset: ego_lane_change_mode " + std::to_string(params.ego_lane_change_mode) +
                                      " is outside the accepted range: an integer in [0, " +
                                      std::to_string(kMaxLaneChangeMode) + "] (a SUMO lane-change mode)");
  if (!valid_lag_alpha(params.accel_lag_alpha))
    throw EnvError("bad_request", "reset: accel_lag_alpha " + number_text(params.accel_lag_alpha) +
                                      " is outside the accepted range: a number in (0, 1] (1: no lag)");
  if (!std::isfinite(params.jerk_weight) || params.jerk_weight < 0.0)
    throw EnvError("bad_request", "reset: jerk_weight " + number_text(params.jerk_weight) +
                                      " is outside the accepted range: a finite number >= 0 (per m/s^2)");
}

}  // namespace lc
