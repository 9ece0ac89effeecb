// Episode layout: where the ego and the traffic start, and the route file SUMO loads for it.
// Deterministic from the reset parameters (the seed drives a fixed, portable generator); no I/O.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "env_types.hpp"

namespace lc {

// Scenario geometry and start rules (docs/design_choices.md, Scenario).
struct LayoutConfig {
  std::string edge_id = "road";       // the road's SUMO edge id
  double road_length_m = 1000.0;      // edge length, m
  int lanes = 2;                      // lanes on the edge
  double ego_start_pos_m = 100.0;     // ego front bumper at reset, m from the road's start
  double buffer_m = 50.0;             // bumper-to-bumper gap kept free around the ego's start, both lanes, m
  double vehicle_length_m = 5.0;      // length of every vehicle (vtypes.add.xml), m
  double min_spacing_m = 7.5;         // least front-to-front distance of placed vehicles (length + minGap), m
  double depart_speed_mps = 8.33;     // initial speed of the ego and the placed traffic, m/s
  double flow_speed_mps = 16.67;      // speed entering traffic is assumed to keep (sets the inflow rate), m/s
  double flow_begin_s = 1.0;          // time the inflow at the road's start begins, s
};

// One traffic vehicle placed at reset.
struct PlacedVehicle {
  std::string id;      // SUMO id
  int lane = 0;        // lane index
  double pos_m = 0.0;  // front bumper position, m
};

// Everything one episode starts from.
struct EpisodeLayout {
  int ego_lane = 0;                     // ego lane at reset
  double ego_pos_m = 0.0;               // ego front bumper at reset, m
  std::vector<PlacedVehicle> traffic;   // placed traffic, sorted by lane then position
  double inflow_per_s_per_lane = 0.0;   // probability per second that a vehicle enters each lane (written
                                        // with 6 decimals; one that rounds to 0 writes no flow)
  std::int64_t sumo_seed = 0;           // SUMO --seed (0 .. 2^31-2)
};

// Length of one lane's road where placed traffic may stand at reset (the road minus the ego's buffer
// zone and the ends), m.
double free_road_length_m(const LayoutConfig& config);
// Most vehicles one lane holds at reset (min_spacing_m apart on the free road).
int max_vehicles_per_lane(const LayoutConfig& config);
// Number of traffic vehicles on the road at reset: round(density * length_km) per lane, or in all if
// !density_per_lane. Throws EnvError("bad_request") for a non-finite or negative density.
int traffic_count(const ResetParams& params, const LayoutConfig& config);
// The layout of the episode given by params; throws EnvError("bad_request") if the traffic cannot fit.
EpisodeLayout make_episode_layout(const ResetParams& params, const LayoutConfig& config);
// SUMO route-file XML for the layout; the ego is "ego" of vehicle type ego_type.
std::string route_file_xml(const EpisodeLayout& layout, const LayoutConfig& config, const std::string& ego_type);

}  // namespace lc
