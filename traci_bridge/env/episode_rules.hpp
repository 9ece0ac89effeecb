// Per-step rules of an episode (docs/design_choices.md, Environment): decision steps, action clipping, episode end; no I/O.
#pragma once

#include "env_types.hpp"

namespace lc {

// True when a lane-change decision is taken on the step that follows `steps_taken` steps.
bool is_decision_step(int steps_taken);
// Commanded acceleration clipped to [kAccelMinMps2, kAccelMaxMps2], m/s^2 (must be finite).
double clip_accel(double accel_mps2);
// Speed to command for one step of acceleration a from speed v: max(0, v + a * dt), m/s.
double commanded_speed(double speed_mps, double accel_mps2, double step_s = kStepLengthS);
// True when the ego's front is within end_margin_m of the road's end.
bool reached_road_end(double ego_pos_m, double road_length_m, double end_margin_m);
// True when the episode's sim time has reached its limit (elapsed_s >= time_limit_s, to 1e-9 s).
bool reached_time_limit(double elapsed_s, double time_limit_s);

}  // namespace lc
