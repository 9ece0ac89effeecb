// Reads what one environment step needs from SUMO through libtraci subscriptions (about one round trip
// per step on top of the simulation step itself).
#pragma once

#include <string>
#include <vector>

#include "observation.hpp"

namespace lc {

// Subscribes to the ego's variables, its leader/follower within range_m, the vehicles within
// context_range_m around it, and the simulation's colliding vehicles and time. Throws libtraci errors.
void subscribe_episode(const std::string& ego_id, double range_m, double context_range_m);
// The subscribed values after the latest step. Throws libtraci errors.
SumoReading read_subscriptions(const std::string& ego_id);

}  // namespace lc
