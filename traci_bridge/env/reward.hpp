// Reward terms of the lane-change task (docs/design_choices.md, Environment) as pure functions of one step's readings.
#pragma once

#include "env_types.hpp"

namespace lc {

// Thresholds and weights of the reward terms.
inline constexpr double kSafeGapM = 25.0;              // d_safe, m
inline constexpr double kSpeedBandLowMps = 13.89;      // lower edge of the rewarded speed band, m/s
inline constexpr double kSpeedBandHighMps = 16.67;     // upper edge of the rewarded speed band, m/s
inline constexpr double kSpeedWeight = 0.1;            // r_spd per m/s of |v - 13.89|
inline constexpr double kLaneChangeCloseReward = -4.0; // r_lc when the front gap is under d_safe
inline constexpr double kLaneChangeFarReward = -20.0;  // r_lc when the front gap is at least d_safe
inline constexpr double kCollisionReward = -200.0;     // r_collision on the collision step
inline constexpr double kJerkWeight = 0.005;           // default r_jerk per m/s^2 of |a_t - a_{t-1}| (the paper)

// What the reward of one step depends on.
struct RewardInputs {
  bool lane_change_decided = false;  // a lane change was decided on this step
  double lane_change_front_gap_m = 0.0;  // d_front of r_lc: d_F0 observed when deciding (before the step), m
  double d_front_m = 0.0;            // d_F0: gap to the ego lane's leader after the step, m
  double d_rear_m = 0.0;             // d_R0: gap to the ego lane's follower after the step, m
  double v_ego_mps = 0.0;            // ego speed after the step, m/s
  double accel_mps2 = 0.0;           // a_t: ego acceleration on this step, m/s^2
  double prev_accel_mps2 = 0.0;      // a_{t-1}: ego acceleration on the previous step (0 after reset), m/s^2
  bool collided = false;             // the ego collided on this step
  double jerk_weight = kJerkWeight;  // r_jerk per m/s^2 of |a_t - a_{t-1}| (ResetParams::jerk_weight), finite >= 0
};

// r_lc: 0 without a lane change; -4 if d_front < 25 m, else -20.
double lane_change_reward(bool lane_change_decided, double d_front_m);
// r_spd: 0 if d_F0 < 25 m; else +0.1|v - 13.89| inside [13.89, 16.67] m/s, -0.1|v - 13.89| outside.
double speed_reward(double v_ego_mps, double d_front_m);
// r_dis: -(25 - min(d_F0, d_R0)) if either gap is <= 25 m, else 0.
double distance_reward(double d_front_m, double d_rear_m);
// r_collision: -200 on the collision step, else 0.
double collision_reward(bool collided);
// r_jerk: -jerk_weight |a_t - a_{t-1}| (jerk_weight 0.005 by default, the paper).
double jerk_reward(double accel_mps2, double prev_accel_mps2, double jerk_weight = kJerkWeight);
// All five terms of one step.
RewardTerms reward_terms(const RewardInputs& in);

}  // namespace lc
