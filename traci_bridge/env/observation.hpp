// State assembly (docs/design_choices.md, Environment) from readings of the ego and the vehicles around it; no I/O.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "env_types.hpp"

namespace lc {

// One other vehicle as read from SUMO.
struct VehicleReading {
  std::string id;          // SUMO vehicle id
  int lane = 0;            // lane index (0 = rightmost)
  double pos_m = 0.0;      // front bumper position along the road, m
  double length_m = 0.0;   // vehicle length, m
  double min_gap_m = 0.0;  // its minGap (SUMO's leader/follower distances leave it out), m
  double speed_mps = 0.0;  // speed, m/s
};

// The ego as read from SUMO.
struct EgoReading {
  int lane = 0;             // lane index (0 = rightmost)
  double pos_m = 0.0;       // front bumper position along the road, m
  double length_m = 0.0;    // vehicle length, m
  double min_gap_m = 0.0;   // its minGap, m
  double speed_mps = 0.0;   // speed, m/s
  double accel_mps2 = 0.0;  // acceleration realised on the last step, m/s^2
};

// A front or rear neighbour of the ego on one lane.
struct Neighbour {
  bool present = false;    // false: no such vehicle was seen
  std::string id;          // SUMO id (empty if absent)
  double gap_m = 0.0;      // bumper-to-bumper gap, m (negative while the bodies overlap)
  double speed_mps = 0.0;  // its speed, m/s
};

// The four neighbours of the state: F/R = front/rear, 1 = the other lane, 0 = the ego's lane.
struct Neighbours {
  Neighbour front_other;  // F1
  Neighbour rear_other;   // R1
  Neighbour front_own;    // F0
  Neighbour rear_own;     // R0
};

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

// The lane the ego would change to: the next lane to the left, or to the right from the leftmost lane.
int target_lane(int ego_lane, int lanes);
// Nearest vehicle on `lane` whose front is at or ahead of the ego's front; gap = its rear - ego front.
Neighbour nearest_ahead(const std::vector<VehicleReading>& vehicles, const EgoReading& ego, int lane);
// Nearest vehicle on `lane` whose front is behind the ego's front; gap = ego rear - its front.
Neighbour nearest_behind(const std::vector<VehicleReading>& vehicles, const EgoReading& ego, int lane);
// Ego-lane leader from SUMO's VAR_LEADER (id, distance without the ego's minGap); absent if id is empty.
Neighbour leader_from_sumo(const std::string& id, double distance_m, const EgoReading& ego,
                           const std::vector<VehicleReading>& vehicles);
// Ego-lane follower from SUMO's VAR_FOLLOWER (id, distance without the follower's minGap); absent if id is
// empty or the follower is not among vehicles.
Neighbour follower_from_sumo(const std::string& id, double distance_m, const std::vector<VehicleReading>& vehicles);
// The missing-vehicle rule: absent, or gap beyond missing_gap_m, reads as gap missing_gap_m and speed v_ego.
Neighbour perceived(const Neighbour& neighbour, double v_ego_mps, double missing_gap_m);
// The ego's neighbours from a reading: own lane from SUMO's leader/follower, the other lane from context.
Neighbours neighbours_of(const SumoReading& reading, int lanes);
// s = {v_F1, d_F1, v_R1, d_R1, v_F0, d_F0, v_R0, d_R0, v_ego, a_ego} with the missing-vehicle rule applied.
std::array<double, kStateDim> assemble_state(const Neighbours& neighbours, const EgoReading& ego,
                                             double missing_gap_m);

// A step result's observation part from a reading: state, both TTCs, cost and the ego's info fields
// (reward terms, flags and actions are left at their defaults).
StepResult observe(const SumoReading& reading, int lanes, double missing_gap_m);

}  // namespace lc
