#include "driving_settings.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace lc::agent {

namespace {
void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("invalid driving settings: " + what);
}
bool finite(double x) { return std::isfinite(x); }
}  // namespace

void validate_ego_lane_change_mode(int mode) {
  if (mode < 0 || mode > kMaxEgoLaneChangeMode)
    throw std::invalid_argument("ego_lane_change_mode " + std::to_string(mode) + " is outside [0, " +
                                std::to_string(kMaxEgoLaneChangeMode) + "] (a SUMO lane-change mode)");
}

void validate_accel_lag_alpha(double alpha) {
  if (!(std::isfinite(alpha) && alpha > 0.0 && alpha <= kNoAccelLag))
    throw std::invalid_argument("accel_lag_alpha " + std::to_string(alpha) + " is outside (0, 1] (1: no lag)");
}

void ShieldSettings::validate() const {
  require(finite(min_gap_m) && min_gap_m >= 0, "lane-change shield min_gap_m must be finite and >= 0");
  require(finite(min_ttc_s) && min_ttc_s >= 0, "lane-change shield min_ttc_s must be finite and >= 0");
}

void LongitudinalShieldSettings::validate() const {
  require(finite(min_gap_m) && min_gap_m >= 0, "longitudinal shield min_gap_m must be finite and >= 0");
  require(finite(brake_mps2) && brake_mps2 > 0, "longitudinal shield brake_mps2 must be finite and > 0");
}

void DrivingSettings::validate() const {
  lane_change_shield.validate();
  validate_ego_lane_change_mode(ego_lane_change_mode);
  longitudinal_shield.validate();
  validate_accel_lag_alpha(accel_lag_alpha);
}

}  // namespace lc::agent
