#include "ttc.hpp"

#include <algorithm>

namespace lc {

double time_to_collision(double gap_m, double closing_speed_mps) {
  if (!(closing_speed_mps > 0.0)) return kNoCollisionTtcS;
  return std::max(gap_m, 0.0) / closing_speed_mps;
}

double leader_ttc(double gap_m, double v_ego_mps, double v_leader_mps) {
  return time_to_collision(gap_m, v_ego_mps - v_leader_mps);
}

double follower_ttc(double gap_m, double v_follower_mps, double v_ego_mps) {
  return time_to_collision(gap_m, v_follower_mps - v_ego_mps);
}

double ttc_cost(double ttc_leader_s, double ttc_follower_s, double threshold_s) {
  const auto risky = [threshold_s](double ttc) { return ttc > 0.0 && ttc < threshold_s; };
  return risky(ttc_leader_s) || risky(ttc_follower_s) ? 1.0 : 0.0;
}

}  // namespace lc
