#include "step_csv.hpp"

#include <fmt/format.h>

#include <cmath>
#include <iterator>

namespace lc {

void put_exact_number(std::string& out, double v) {
  if (std::isinf(v))
    out += v > 0 ? "inf" : "-inf";
  else if (std::isnan(v))
    out += "nan";
  else
    fmt::format_to(std::back_inserter(out), "{}", v);
}

std::string step_csv_header() {
  std::string h = "episode,seed,step,sim_time_s";
  for (const char* name : kStateNames) h += std::string(",") + name;
  h +=
      ",accel_commanded_mps2,lane_change_commanded,lane_change_used,accel_executed_mps2,lane_change_executed"
      ",r_lc,r_spd,r_dis,r_collision,r_jerk,reward,cost,ttc_leader_s,ttc_follower_s"
      ",collided,terminated,truncated,lane_change_allowed,ego_lane,ego_pos_m,ego_speed_mps";
  return h;
}

std::string step_csv_row(int episode, std::uint64_t seed, const Action& sent, const StepResult& r) {
  std::string out;
  out.reserve(400);
  fmt::format_to(std::back_inserter(out), "{},{},{},", episode, seed, r.episode_step);
  put_exact_number(out, r.sim_time_s);
  for (double v : r.state) {
    out += ',';
    put_exact_number(out, v);
  }
  out += ',';
  put_exact_number(out, sent.accel_mps2);
  fmt::format_to(std::back_inserter(out), ",{},{},", sent.lane_change, r.lane_change_commanded);
  put_exact_number(out, r.accel_executed_mps2);
  fmt::format_to(std::back_inserter(out), ",{}", r.lane_change_executed ? 1 : 0);
  for (double v : {r.terms.r_lc, r.terms.r_spd, r.terms.r_dis, r.terms.r_collision, r.terms.r_jerk, r.reward, r.cost,
                   r.ttc_leader_s, r.ttc_follower_s}) {
    out += ',';
    put_exact_number(out, v);
  }
  fmt::format_to(std::back_inserter(out), ",{},{},{},{},{},", r.collided ? 1 : 0, r.terminated ? 1 : 0,
                 r.truncated ? 1 : 0, r.lane_change_allowed ? 1 : 0, r.ego_lane);
  put_exact_number(out, r.ego_pos_m);
  out += ',';
  put_exact_number(out, r.ego_speed_mps);
  return out;
}

}  // namespace lc
