// Reads what one environment step needs from SUMO through libtraci subscriptions (about one round trip
// per step on top of the simulation step itself).
#pragma once

#include <string>
#include <vector>

#include "observation.hpp"

namespace lc {

// Everything read from SUMO after one simulation step.
struct SumoReading {
  bool ego_present = false;               // false: the ego is no longer in the simulation
  EgoReading ego;                         // the ego's own variables
  std::string leader_id;                  // VAR_LEADER id on the ego's lane ("" if none)
  double leader_distance_m = -1.0;        // VAR_LEADER distance (minGap excluded), m
  std::string follower_id;                // VAR_FOLLOWER id on the ego's lane ("" if none)
  double follower_distance_m = -1.0;      // VAR_FOLLOWER distance (follower's minGap excluded), m
  std::vector<VehicleReading> vehicles;   // vehicles within the context range, ego excluded
  std::vector<std::string> colliding_ids; // vehicles SUMO registered in a collision on this step
  double sim_time_s = 0.0;                // SUMO time, s
};

// Subscribes to the ego's variables, its leader/follower within range_m, the vehicles within
// context_range_m around it, and the simulation's colliding vehicles and time. Throws libtraci errors.
void subscribe_episode(const std::string& ego_id, double range_m, double context_range_m);
// The subscribed values after the latest step. Throws libtraci errors.
SumoReading read_subscriptions(const std::string& ego_id);
// The ego's neighbours from a reading: own lane from SUMO's leader/follower, the other lane from context.
Neighbours neighbours_of(const SumoReading& reading, int lanes);

}  // namespace lc
