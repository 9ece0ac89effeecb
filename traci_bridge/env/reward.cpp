#include "reward.hpp"

#include <algorithm>
#include <cmath>

namespace lc {

double lane_change_reward(bool lane_change_decided, double d_front_m) {
  if (!lane_change_decided) return 0.0;
  return d_front_m < kSafeGapM ? kLaneChangeCloseReward : kLaneChangeFarReward;
}

double speed_reward(double v_ego_mps, double d_front_m) {
  if (d_front_m < kSafeGapM) return 0.0;
  const double deviation = std::abs(v_ego_mps - kSpeedBandLowMps);
  const bool in_band = v_ego_mps >= kSpeedBandLowMps && v_ego_mps <= kSpeedBandHighMps;
  return in_band ? kSpeedWeight * deviation : -kSpeedWeight * deviation;
}

double distance_reward(double d_front_m, double d_rear_m) {
  if (d_front_m > kSafeGapM && d_rear_m > kSafeGapM) return 0.0;
  return -(kSafeGapM - std::min(d_front_m, d_rear_m));
}

double collision_reward(bool collided) { return collided ? kCollisionReward : 0.0; }

static_assert(ResetParams{}.jerk_weight == kJerkWeight, "a reset's default jerk weight is the paper's");

double jerk_reward(double accel_mps2, double prev_accel_mps2, double jerk_weight) {
  return -jerk_weight * std::abs(accel_mps2 - prev_accel_mps2);
}

RewardTerms reward_terms(const RewardInputs& in) {
  RewardTerms terms;
  terms.r_lc = lane_change_reward(in.lane_change_decided, in.lane_change_front_gap_m);
  terms.r_spd = speed_reward(in.v_ego_mps, in.d_front_m);
  terms.r_dis = distance_reward(in.d_front_m, in.d_rear_m);
  terms.r_collision = collision_reward(in.collided);
  terms.r_jerk = jerk_reward(in.accel_mps2, in.prev_accel_mps2, in.jerk_weight);
  return terms;
}

}  // namespace lc
