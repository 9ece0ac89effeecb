#include "observation.hpp"

#include "ttc.hpp"

namespace lc {

int target_lane(int ego_lane, int lanes) { return ego_lane + 1 < lanes ? ego_lane + 1 : ego_lane - 1; }

Neighbour nearest_ahead(const std::vector<VehicleReading>& vehicles, const EgoReading& ego, int lane) {
  Neighbour best;
  for (const auto& v : vehicles) {
    if (v.lane != lane || v.pos_m < ego.pos_m) continue;
    const double gap = v.pos_m - v.length_m - ego.pos_m;
    if (!best.present || gap < best.gap_m) best = {true, v.id, gap, v.speed_mps};
  }
  return best;
}

Neighbour nearest_behind(const std::vector<VehicleReading>& vehicles, const EgoReading& ego, int lane) {
  Neighbour best;
  for (const auto& v : vehicles) {
    if (v.lane != lane || v.pos_m >= ego.pos_m) continue;
    const double gap = ego.pos_m - ego.length_m - v.pos_m;
    if (!best.present || gap < best.gap_m) best = {true, v.id, gap, v.speed_mps};
  }
  return best;
}

namespace {
const VehicleReading* find_vehicle(const std::vector<VehicleReading>& vehicles, const std::string& id) {
  for (const auto& v : vehicles)
    if (v.id == id) return &v;
  return nullptr;
}
}  // namespace

Neighbour leader_from_sumo(const std::string& id, double distance_m, const EgoReading& ego,
                           const std::vector<VehicleReading>& vehicles) {
  const VehicleReading* v = id.empty() ? nullptr : find_vehicle(vehicles, id);
  if (v == nullptr) return {};
  return {true, id, distance_m + ego.min_gap_m, v->speed_mps};
}

Neighbour follower_from_sumo(const std::string& id, double distance_m, const std::vector<VehicleReading>& vehicles) {
  const VehicleReading* v = id.empty() ? nullptr : find_vehicle(vehicles, id);
  if (v == nullptr) return {};
  return {true, id, distance_m + v->min_gap_m, v->speed_mps};
}

Neighbour perceived(const Neighbour& neighbour, double v_ego_mps, double missing_gap_m) {
  if (neighbour.present && neighbour.gap_m <= missing_gap_m) return neighbour;
  return {false, "", missing_gap_m, v_ego_mps};
}

Neighbours neighbours_of(const SumoReading& reading, int lanes) {
  Neighbours n;
  const int other = target_lane(reading.ego.lane, lanes);
  n.front_other = nearest_ahead(reading.vehicles, reading.ego, other);
  n.rear_other = nearest_behind(reading.vehicles, reading.ego, other);
  n.front_own = leader_from_sumo(reading.leader_id, reading.leader_distance_m, reading.ego, reading.vehicles);
  n.rear_own = follower_from_sumo(reading.follower_id, reading.follower_distance_m, reading.vehicles);
  return n;
}

std::array<double, kStateDim> assemble_state(const Neighbours& neighbours, const EgoReading& ego,
                                             double missing_gap_m) {
  const auto f1 = perceived(neighbours.front_other, ego.speed_mps, missing_gap_m);
  const auto r1 = perceived(neighbours.rear_other, ego.speed_mps, missing_gap_m);
  const auto f0 = perceived(neighbours.front_own, ego.speed_mps, missing_gap_m);
  const auto r0 = perceived(neighbours.rear_own, ego.speed_mps, missing_gap_m);
  std::array<double, kStateDim> s{};
  s[kVF1] = f1.speed_mps;
  s[kDF1] = f1.gap_m;
  s[kVR1] = r1.speed_mps;
  s[kDR1] = r1.gap_m;
  s[kVF0] = f0.speed_mps;
  s[kDF0] = f0.gap_m;
  s[kVR0] = r0.speed_mps;
  s[kDR0] = r0.gap_m;
  s[kVEgo] = ego.speed_mps;
  s[kAEgo] = ego.accel_mps2;
  return s;
}

StepResult observe(const SumoReading& reading, int lanes, double missing_gap_m) {
  StepResult r;
  r.state = assemble_state(neighbours_of(reading, lanes), reading.ego, missing_gap_m);
  r.ttc_leader_s = leader_ttc(r.state[kDF0], reading.ego.speed_mps, r.state[kVF0]);
  r.ttc_follower_s = follower_ttc(r.state[kDR0], r.state[kVR0], reading.ego.speed_mps);
  r.cost = ttc_cost(r.ttc_leader_s, r.ttc_follower_s);
  r.ego_lane = reading.ego.lane;
  r.ego_pos_m = reading.ego.pos_m;
  r.ego_speed_mps = reading.ego.speed_mps;
  r.accel_executed_mps2 = reading.ego.accel_mps2;
  r.sim_time_s = reading.sim_time_s;
  return r;
}

}  // namespace lc
