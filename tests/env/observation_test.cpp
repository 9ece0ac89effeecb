#include <gtest/gtest.h>

#include <cmath>

#include "observation.hpp"

namespace lc {
namespace {

VehicleReading veh(const std::string& id, int lane, double pos, double speed) {
  return {id, lane, pos, 5.0, 2.5, speed};
}

EgoReading ego_at(int lane, double pos, double speed) { return {lane, pos, 5.0, 2.5, speed, 0.5}; }

TEST(TargetLane, TwoLanesSwap) {
  EXPECT_EQ(target_lane(0, 2), 1);
  EXPECT_EQ(target_lane(1, 2), 0);
}

TEST(Nearest, PicksClosestAheadAndBehindOnTheLane) {
  const EgoReading ego = ego_at(0, 100.0, 10.0);
  const std::vector<VehicleReading> vs = {veh("a", 1, 150.0, 11.0), veh("b", 1, 130.0, 12.0),
                                          veh("c", 1, 80.0, 9.0),   veh("d", 1, 60.0, 8.0),
                                          veh("e", 0, 120.0, 7.0)};
  const Neighbour f = nearest_ahead(vs, ego, 1);
  ASSERT_TRUE(f.present);
  EXPECT_EQ(f.id, "b");
  EXPECT_NEAR(f.gap_m, 130.0 - 5.0 - 100.0, 1e-12);
  EXPECT_EQ(f.speed_mps, 12.0);
  const Neighbour r = nearest_behind(vs, ego, 1);
  ASSERT_TRUE(r.present);
  EXPECT_EQ(r.id, "c");
  EXPECT_NEAR(r.gap_m, 100.0 - 5.0 - 80.0, 1e-12);
  EXPECT_FALSE(nearest_behind(vs, ego, 0).present);
}

TEST(Nearest, SideBySideVehicleHasNegativeGap) {
  const EgoReading ego = ego_at(0, 100.0, 10.0);
  const Neighbour f = nearest_ahead({veh("s", 1, 102.0, 10.0)}, ego, 1);
  ASSERT_TRUE(f.present);
  EXPECT_NEAR(f.gap_m, -3.0, 1e-12);
}

TEST(FromSumo, LeaderAddsEgoMinGapFollowerAddsItsOwn) {
  EgoReading ego = ego_at(0, 100.0, 10.0);
  ego.min_gap_m = 1.0;
  std::vector<VehicleReading> vs = {veh("L", 0, 130.0, 9.0), veh("R", 0, 70.0, 11.0)};
  vs[1].min_gap_m = 3.0;
  const Neighbour l = leader_from_sumo("L", 24.0, ego, vs);
  ASSERT_TRUE(l.present);
  EXPECT_NEAR(l.gap_m, 25.0, 1e-12);
  EXPECT_EQ(l.speed_mps, 9.0);
  const Neighbour r = follower_from_sumo("R", 22.0, vs);
  ASSERT_TRUE(r.present);
  EXPECT_NEAR(r.gap_m, 25.0, 1e-12);
  EXPECT_FALSE(leader_from_sumo("", -1.0, ego, vs).present);
  EXPECT_FALSE(follower_from_sumo("unknown", 5.0, vs).present);
}

TEST(Perceived, MissingOrFarReadsAsMissingGapAndEgoSpeed) {
  const Neighbour absent = perceived(Neighbour{}, 12.0, 200.0);
  EXPECT_EQ(absent.gap_m, 200.0);
  EXPECT_EQ(absent.speed_mps, 12.0);
  const Neighbour far = perceived({true, "x", 200.5, 3.0}, 12.0, 200.0);
  EXPECT_EQ(far.gap_m, 200.0);
  EXPECT_EQ(far.speed_mps, 12.0);
  const Neighbour edge = perceived({true, "x", 200.0, 3.0}, 12.0, 200.0);
  EXPECT_EQ(edge.gap_m, 200.0);
  EXPECT_EQ(edge.speed_mps, 3.0);
}

TEST(AssembleState, PaperOrder) {
  Neighbours n;
  n.front_other = {true, "a", 11.0, 1.0};
  n.rear_other = {true, "b", 12.0, 2.0};
  n.front_own = {true, "c", 13.0, 3.0};
  n.rear_own = {};
  const auto s = assemble_state(n, ego_at(0, 100.0, 10.0), 200.0);
  EXPECT_EQ(s[kVF1], 1.0);
  EXPECT_EQ(s[kDF1], 11.0);
  EXPECT_EQ(s[kVR1], 2.0);
  EXPECT_EQ(s[kDR1], 12.0);
  EXPECT_EQ(s[kVF0], 3.0);
  EXPECT_EQ(s[kDF0], 13.0);
  EXPECT_EQ(s[kVR0], 10.0);
  EXPECT_EQ(s[kDR0], 200.0);
  EXPECT_EQ(s[kVEgo], 10.0);
  EXPECT_EQ(s[kAEgo], 0.5);
}

}  // namespace
}  // namespace lc

namespace lc {
namespace {

TEST(NeighboursOf, OwnLaneFromSumoLeaderFollowerOtherLaneFromContext) {
  SumoReading reading;
  reading.ego_present = true;
  reading.ego = {1, 300.0, 5.0, 2.5, 14.0, 0.0};
  reading.vehicles = {{"own_front", 1, 340.0, 5.0, 2.5, 13.0}, {"own_rear", 1, 250.0, 5.0, 2.0, 15.0},
                      {"other_front", 0, 310.0, 5.0, 2.5, 12.0}, {"other_rear", 0, 280.0, 5.0, 2.5, 16.0},
                      {"other_far", 0, 420.0, 5.0, 2.5, 11.0}};
  reading.leader_id = "own_front";
  reading.leader_distance_m = 340.0 - 5.0 - 300.0 - 2.5;  // SUMO leaves out the ego's minGap
  reading.follower_id = "own_rear";
  reading.follower_distance_m = 300.0 - 5.0 - 250.0 - 2.0;  // and the follower's
  const Neighbours n = neighbours_of(reading, 2);
  EXPECT_EQ(n.front_own.id, "own_front");
  EXPECT_NEAR(n.front_own.gap_m, 35.0, 1e-12);
  EXPECT_EQ(n.front_own.speed_mps, 13.0);
  EXPECT_EQ(n.rear_own.id, "own_rear");
  EXPECT_NEAR(n.rear_own.gap_m, 45.0, 1e-12);
  EXPECT_EQ(n.front_other.id, "other_front");
  EXPECT_NEAR(n.front_other.gap_m, 5.0, 1e-12);
  EXPECT_EQ(n.rear_other.id, "other_rear");
  EXPECT_NEAR(n.rear_other.gap_m, 15.0, 1e-12);
}

TEST(NeighboursOf, NoLeaderOrFollowerIsAbsent) {
  SumoReading reading;
  reading.ego = {0, 100.0, 5.0, 2.5, 10.0, 0.0};
  const Neighbours n = neighbours_of(reading, 2);
  EXPECT_FALSE(n.front_own.present);
  EXPECT_FALSE(n.rear_own.present);
  EXPECT_FALSE(n.front_other.present);
  EXPECT_FALSE(n.rear_other.present);
  const auto s = assemble_state(n, reading.ego, 200.0);
  EXPECT_EQ(s[kDF0], 200.0);
  EXPECT_EQ(s[kVR1], 10.0);
}

}  // namespace
}  // namespace lc

namespace lc {
namespace {

TEST(Observe, CostFromClosingLeaderAndFollower) {
  SumoReading reading;
  reading.ego = {0, 300.0, 5.0, 2.5, 14.0, 1.5};
  reading.sim_time_s = 12.3;
  reading.vehicles = {{"lead", 0, 330.0, 5.0, 2.5, 10.0}, {"rear", 0, 250.0, 5.0, 2.5, 14.0}};
  reading.leader_id = "lead";
  reading.leader_distance_m = 330.0 - 5.0 - 300.0 - 2.5;
  reading.follower_id = "rear";
  reading.follower_distance_m = 300.0 - 5.0 - 250.0 - 2.5;
  StepResult r = observe(reading, 2, 200.0);
  EXPECT_NEAR(r.ttc_leader_s, 25.0 / 4.0, 1e-12);  // 6.25 s: no cost
  EXPECT_TRUE(std::isinf(r.ttc_follower_s));        // same speed: not closing
  EXPECT_EQ(r.cost, 0.0);
  EXPECT_EQ(r.ego_pos_m, 300.0);
  EXPECT_EQ(r.sim_time_s, 12.3);
  EXPECT_EQ(r.state[kAEgo], 1.5);

  reading.vehicles[1].speed_mps = 40.0;  // follower closing at 26 m/s over 45 m: 1.73 s
  r = observe(reading, 2, 200.0);
  EXPECT_NEAR(r.ttc_follower_s, 45.0 / 26.0, 1e-12);
  EXPECT_EQ(r.cost, 1.0);
}

}  // namespace
}  // namespace lc
