// Time to collision and the safety cost of docs/design_choices.md, Environment, as pure functions.
#pragma once

#include <limits>

namespace lc {

inline constexpr double kTtcThresholdS = 2.7;  // cost is 1 when 0 < TTC < this, s
inline constexpr double kNoCollisionTtcS = std::numeric_limits<double>::infinity();  // not closing

// Standard TTC: gap / closing speed; infinite when not closing (closing <= 0); 0 once the gap is <= 0.
double time_to_collision(double gap_m, double closing_speed_mps);
// TTC to the leader: closing speed v_ego - v_leader.
double leader_ttc(double gap_m, double v_ego_mps, double v_leader_mps);
// TTC to the follower: closing speed v_follower - v_ego.
double follower_ttc(double gap_m, double v_follower_mps, double v_ego_mps);
// Cost c_t: 1 if 0 < TTC < threshold for the leader or the follower, else 0.
double ttc_cost(double ttc_leader_s, double ttc_follower_s, double threshold_s = kTtcThresholdS);

}  // namespace lc
