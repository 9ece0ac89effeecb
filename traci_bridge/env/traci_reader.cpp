#include "traci_reader.hpp"

#include <libsumo/libtraci.h>

#include <algorithm>
#include <memory>

namespace lc {
namespace {

double as_double(const libsumo::TraCIResults& r, int var) {
  const auto it = r.find(var);
  if (it == r.end()) throw libsumo::TraCIException("subscription result " + std::to_string(var) + " missing");
  const auto d = std::dynamic_pointer_cast<libsumo::TraCIDouble>(it->second);
  if (d) return d->value;
  const auto i = std::dynamic_pointer_cast<libsumo::TraCIInt>(it->second);
  if (i) return i->value;
  throw libsumo::TraCIException("subscription result " + std::to_string(var) + " is not a number");
}

// VAR_LEADER / VAR_FOLLOWER arrive as (id, distance) in a TraCIRoadPosition.
std::pair<std::string, double> as_id_distance(const libsumo::TraCIResults& r, int var) {
  const auto it = r.find(var);
  if (it == r.end()) throw libsumo::TraCIException("subscription result " + std::to_string(var) + " missing");
  const auto rp = std::dynamic_pointer_cast<libsumo::TraCIRoadPosition>(it->second);
  if (!rp) throw libsumo::TraCIException("subscription result " + std::to_string(var) + " is not (id, distance)");
  return {rp->edgeID, rp->pos};
}

const std::vector<int> kEgoVars = {libsumo::VAR_SPEED,        libsumo::VAR_ACCELERATION, libsumo::VAR_LANE_INDEX,
                                   libsumo::VAR_LANEPOSITION, libsumo::VAR_LENGTH,       libsumo::VAR_MINGAP,
                                   libsumo::VAR_LEADER,       libsumo::VAR_FOLLOWER};
const std::vector<int> kContextVars = {libsumo::VAR_SPEED, libsumo::VAR_LANE_INDEX, libsumo::VAR_LANEPOSITION,
                                       libsumo::VAR_LENGTH, libsumo::VAR_MINGAP};

VehicleReading read_vehicle_directly(const std::string& id) {
  VehicleReading v;
  v.id = id;
  v.lane = libtraci::Vehicle::getLaneIndex(id);
  v.pos_m = libtraci::Vehicle::getLanePosition(id);
  v.length_m = libtraci::Vehicle::getLength(id);
  v.min_gap_m = libtraci::Vehicle::getMinGap(id);
  v.speed_mps = libtraci::Vehicle::getSpeed(id);
  return v;
}

}  // namespace

void subscribe_episode(const std::string& ego_id, double range_m, double context_range_m) {
  libsumo::TraCIResults params;
  params[libsumo::VAR_LEADER] = std::make_shared<libsumo::TraCIDouble>(range_m);
  params[libsumo::VAR_FOLLOWER] = std::make_shared<libsumo::TraCIDouble>(range_m);
  libtraci::Vehicle::subscribe(ego_id, kEgoVars, libsumo::INVALID_DOUBLE_VALUE, libsumo::INVALID_DOUBLE_VALUE,
                               params);
  libtraci::Vehicle::subscribeContext(ego_id, libsumo::CMD_GET_VEHICLE_VARIABLE, context_range_m, kContextVars);
  libtraci::Simulation::subscribe(std::vector<int>{libsumo::VAR_COLLIDING_VEHICLES_IDS, libsumo::VAR_TIME});
}

SumoReading read_subscriptions(const std::string& ego_id) {
  SumoReading out;
  const auto sim = libtraci::Simulation::getSubscriptionResults("");
  out.sim_time_s = as_double(sim, libsumo::VAR_TIME);
  const auto coll = sim.find(libsumo::VAR_COLLIDING_VEHICLES_IDS);
  if (coll != sim.end()) {
    if (const auto list = std::dynamic_pointer_cast<libsumo::TraCIStringList>(coll->second)) out.colliding_ids = list->value;
  }
  const auto ego = libtraci::Vehicle::getSubscriptionResults(ego_id);
  if (ego.empty()) return out;  // the ego has left the simulation
  out.ego_present = true;
  out.ego.speed_mps = as_double(ego, libsumo::VAR_SPEED);
  out.ego.accel_mps2 = as_double(ego, libsumo::VAR_ACCELERATION);
  out.ego.lane = static_cast<int>(as_double(ego, libsumo::VAR_LANE_INDEX));
  out.ego.pos_m = as_double(ego, libsumo::VAR_LANEPOSITION);
  out.ego.length_m = as_double(ego, libsumo::VAR_LENGTH);
  out.ego.min_gap_m = as_double(ego, libsumo::VAR_MINGAP);
  std::tie(out.leader_id, out.leader_distance_m) = as_id_distance(ego, libsumo::VAR_LEADER);
  std::tie(out.follower_id, out.follower_distance_m) = as_id_distance(ego, libsumo::VAR_FOLLOWER);
  for (const auto& [id, vars] : libtraci::Vehicle::getContextSubscriptionResults(ego_id)) {
    if (id == ego_id) continue;
    VehicleReading v;
    v.id = id;
    v.speed_mps = as_double(vars, libsumo::VAR_SPEED);
    v.lane = static_cast<int>(as_double(vars, libsumo::VAR_LANE_INDEX));
    v.pos_m = as_double(vars, libsumo::VAR_LANEPOSITION);
    v.length_m = as_double(vars, libsumo::VAR_LENGTH);
    v.min_gap_m = as_double(vars, libsumo::VAR_MINGAP);
    out.vehicles.push_back(std::move(v));
  }
  // A leader or follower outside the context range (rare) is read directly.
  for (const std::string* id : {&out.leader_id, &out.follower_id}) {
    if (id->empty()) continue;
    const bool seen = std::any_of(out.vehicles.begin(), out.vehicles.end(),
                                  [&](const VehicleReading& v) { return v.id == *id; });
    if (!seen) out.vehicles.push_back(read_vehicle_directly(*id));
  }
  return out;
}

}  // namespace lc
