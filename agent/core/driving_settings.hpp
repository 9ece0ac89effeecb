// What a policy drives with besides its actor, all settings of its training that evaluation must reproduce: the
// lane-change shield, the longitudinal shield, the ego's SUMO lane-change mode and its actuator lag. The learner does
// not read them; a PasacAgent carries them so that its checkpoints echo them and its exported policies keep them
// (policy.hpp). The agent program owns them in its config ([shield] and [env], app/run/train_config.hpp) and applies
// them (app/driving/).
#pragma once

namespace lc::agent {

// Highest SUMO lane-change mode (12 bits; lc::kMaxLaneChangeMode of the protocol).
inline constexpr int kMaxEgoLaneChangeMode = 4095;

// Throws std::invalid_argument naming a lane-change mode outside [0, kMaxEgoLaneChangeMode].
void validate_ego_lane_change_mode(int mode);

// Actuator lag factor that executes the command itself (lc::kNoLagAlpha of the environment).
inline constexpr double kNoAccelLag = 1.0;

// Throws std::invalid_argument naming an actuator lag factor outside (0, 1].
void validate_accel_lag_alpha(double alpha);

// The lane-change shield (not in the paper): a change is offered to the policy only when the target lane's
// gaps and TTCs are above these limits. Applied to the lane-change mask when acting, so also to every stored
// transition's mask and so to every target, and kept with an exported policy so evaluation applies it too.
struct ShieldSettings {
  bool enabled = false;     // shield.lane_change: mask unsafe lane changes
  double min_gap_m = 10.0;  // shield.lane_change_min_gap_m: least front and rear bumper gap on the target lane, m
  double min_ttc_s = 2.7;   // shield.lane_change_min_ttc_s: least TTC to the target lane's front and rear vehicles, s

  // Throws std::invalid_argument naming a limit that is negative or non-finite.
  void validate() const;
};

// The longitudinal safety layer (not in the paper): the commanded acceleration is capped so that the ego's speed
// stays under the speed from which braking at brake_mps2 matches its leader's speed min_gap_m behind it
// (app/driving/longitudinal_shield.hpp). Applied to every action taken in training and evaluation, and kept with an
// exported policy.
struct LongitudinalShieldSettings {
  bool enabled = false;      // shield.longitudinal: cap the acceleration when closing on the leader
  double min_gap_m = 2.0;    // shield.longitudinal_gap_m: bumper gap left once the ego has matched the leader, m
  double brake_mps2 = 0.5;   // shield.longitudinal_brake_mps2: the constant braking the bound plans with, m/s^2

  // Throws std::invalid_argument naming a setting that is negative or non-finite.
  void validate() const;
};

// How a policy drives besides its actor, all settings of its training: the caller applies them when acting.
struct DrivingSettings {
  ShieldSettings lane_change_shield;               // applied to lane_change_allowed
  int ego_lane_change_mode = 0;                    // env.ego_lane_change_mode: sent with every reset, in [0, 4095]
  LongitudinalShieldSettings longitudinal_shield;  // applied to the commanded acceleration
  double accel_lag_alpha = kNoAccelLag;            // env.accel_lag_alpha: sent with every reset, in (0, 1]

  // Throws std::invalid_argument naming a setting out of range.
  void validate() const;
};

}  // namespace lc::agent
