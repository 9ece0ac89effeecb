#include "episode_rules.hpp"

#include <algorithm>

namespace lc {

bool is_decision_step(int steps_taken) { return steps_taken % kDecisionPeriodSteps == 0; }

double clip_accel(double accel_mps2) { return std::clamp(accel_mps2, kAccelMinMps2, kAccelMaxMps2); }

double commanded_speed(double speed_mps, double accel_mps2, double step_s) {
  return std::max(0.0, speed_mps + accel_mps2 * step_s);
}

bool reached_road_end(double ego_pos_m, double road_length_m, double end_margin_m) {
  return ego_pos_m >= road_length_m - end_margin_m;
}

bool reached_time_limit(double elapsed_s, double time_limit_s) { return elapsed_s >= time_limit_s - 1e-9; }

}  // namespace lc
