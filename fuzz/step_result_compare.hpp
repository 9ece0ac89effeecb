// Field-by-field comparison of two StepResults (the one-pass and the tree decoder must agree).
#pragma once

#include <string>

#include "env_types.hpp"

namespace lc::fuzz {

// Name of the first field where a and b differ, or "" when they are equal (doubles compared with ==).
inline std::string first_difference(const StepResult& a, const StepResult& b) {
  for (int i = 0; i < kStateDim; ++i)
    if (a.state[i] != b.state[i]) return "state[" + std::to_string(i) + "]";
  const auto differs = [](double x, double y) { return !(x == y); };
  if (differs(a.reward, b.reward)) return "reward";
  if (differs(a.terms.r_lc, b.terms.r_lc)) return "r_lc";
  if (differs(a.terms.r_spd, b.terms.r_spd)) return "r_spd";
  if (differs(a.terms.r_dis, b.terms.r_dis)) return "r_dis";
  if (differs(a.terms.r_collision, b.terms.r_collision)) return "r_collision";
  if (differs(a.terms.r_jerk, b.terms.r_jerk)) return "r_jerk";
  if (differs(a.cost, b.cost)) return "cost";
  if (differs(a.ttc_leader_s, b.ttc_leader_s)) return "ttc_leader_s";
  if (differs(a.ttc_follower_s, b.ttc_follower_s)) return "ttc_follower_s";
  if (a.terminated != b.terminated) return "terminated";
  if (a.truncated != b.truncated) return "truncated";
  if (a.lane_change_allowed != b.lane_change_allowed) return "lane_change_allowed";
  if (a.collided != b.collided) return "collided";
  if (a.lane_change_executed != b.lane_change_executed) return "lane_change_executed";
  if (a.lane_change_commanded != b.lane_change_commanded) return "lane_change_commanded";
  if (differs(a.accel_commanded_mps2, b.accel_commanded_mps2)) return "accel_commanded_mps2";
  if (differs(a.accel_executed_mps2, b.accel_executed_mps2)) return "accel_executed_mps2";
  if (a.ego_lane != b.ego_lane) return "ego_lane";
  if (differs(a.ego_pos_m, b.ego_pos_m)) return "ego_pos_m";
  if (differs(a.ego_speed_mps, b.ego_speed_mps)) return "ego_speed_mps";
  if (differs(a.sim_time_s, b.sim_time_s)) return "sim_time_s";
  if (a.episode_step != b.episode_step) return "episode_step";
  return "";
}

}  // namespace lc::fuzz
