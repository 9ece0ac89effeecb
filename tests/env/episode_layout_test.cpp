#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "episode_layout.hpp"

namespace lc {
namespace {

ResetParams params(std::uint64_t seed, double density, bool per_lane = true) {
  ResetParams p;
  p.seed = seed;
  p.density_veh_per_km = density;
  p.density_per_lane = per_lane;
  return p;
}

TEST(TrafficCount, PerLaneAndTotal) {
  const LayoutConfig c;
  EXPECT_EQ(traffic_count(params(0, 15.0, true), c), 30);
  EXPECT_EQ(traffic_count(params(0, 15.0, false), c), 15);
  EXPECT_EQ(traffic_count(params(0, 0.0), c), 0);
  EXPECT_THROW(traffic_count(params(0, -1.0), c), EnvError);
  EXPECT_THROW(traffic_count(params(0, std::nan("")), c), EnvError);
}

TEST(Layout, CountsPerLaneMatchDensity) {
  const LayoutConfig c;
  for (double density : {10.0, 15.0, 18.0}) {
    const auto layout = make_episode_layout(params(3, density), c);
    for (int lane = 0; lane < 2; ++lane) {
      const auto n = std::count_if(layout.traffic.begin(), layout.traffic.end(),
                                   [&](const PlacedVehicle& v) { return v.lane == lane; });
      EXPECT_EQ(n, std::lround(density)) << density << " lane " << lane;
    }
  }
  const auto odd = make_episode_layout(params(3, 15.0, false), c);
  EXPECT_EQ(odd.traffic.size(), 15u);
}

TEST(Layout, BufferAroundEgoIsFreeAndVehiclesDoNotOverlap) {
  const LayoutConfig c;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const auto layout = make_episode_layout(params(seed, 18.0), c);
    for (const auto& v : layout.traffic) {
      const double gap_ahead = v.pos_m - c.vehicle_length_m - layout.ego_pos_m;
      const double gap_behind = layout.ego_pos_m - c.vehicle_length_m - v.pos_m;
      EXPECT_TRUE(gap_ahead >= c.buffer_m - 1e-9 || gap_behind >= c.buffer_m - 1e-9)
          << "seed " << seed << " vehicle " << v.id << " at " << v.pos_m;
      EXPECT_GE(v.pos_m, c.vehicle_length_m);
      EXPECT_LE(v.pos_m, c.road_length_m);
    }
    for (int lane = 0; lane < 2; ++lane) {
      std::vector<double> pos;
      for (const auto& v : layout.traffic)
        if (v.lane == lane) pos.push_back(v.pos_m);
      std::sort(pos.begin(), pos.end());
      for (size_t i = 1; i < pos.size(); ++i) EXPECT_GE(pos[i] - pos[i - 1], c.min_spacing_m - 1e-9);
    }
  }
}

TEST(Layout, SameSeedSameLayoutOtherSeedDifferent) {
  const LayoutConfig c;
  const auto a = make_episode_layout(params(7, 15.0), c);
  const auto b = make_episode_layout(params(7, 15.0), c);
  const auto d = make_episode_layout(params(8, 15.0), c);
  EXPECT_EQ(route_file_xml(a, c, "ego"), route_file_xml(b, c, "ego"));
  EXPECT_NE(route_file_xml(a, c, "ego"), route_file_xml(d, c, "ego"));
  EXPECT_EQ(a.sumo_seed, b.sumo_seed);
  EXPECT_NE(a.sumo_seed, d.sumo_seed);
  EXPECT_GE(a.sumo_seed, 0);
  EXPECT_LT(a.sumo_seed, 2147483647);
}

TEST(Layout, TooDenseIsABadRequest) {
  const LayoutConfig c;
  try {
    make_episode_layout(params(1, 150.0), c);
    FAIL() << "expected EnvError";
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "bad_request");
    EXPECT_NE(std::string(e.what()).find("does not fit"), std::string::npos);
  }
}

TEST(Layout, InflowKeepsDensityAtFlowSpeed) {
  const LayoutConfig c;
  EXPECT_NEAR(make_episode_layout(params(1, 15.0), c).inflow_per_s_per_lane, 15.0 / 1000.0 * 16.67, 1e-12);
  EXPECT_NEAR(make_episode_layout(params(1, 15.0, false), c).inflow_per_s_per_lane, 7.5 / 1000.0 * 16.67, 1e-12);
  EXPECT_EQ(make_episode_layout(params(1, 0.0), c).inflow_per_s_per_lane, 0.0);
}

TEST(RouteFile, NamesEgoTrafficAndInflow) {
  const LayoutConfig c;
  const auto layout = make_episode_layout(params(2, 10.0), c);
  const std::string xml = route_file_xml(layout, c, "ego_sumo");
  EXPECT_NE(xml.find("<vehicle id=\"ego\" type=\"ego_sumo\""), std::string::npos);
  EXPECT_NE(xml.find("departSpeed=\"8.330\""), std::string::npos);
  EXPECT_NE(xml.find("<flow id=\"inflow_0\""), std::string::npos);
  EXPECT_NE(xml.find("<flow id=\"inflow_1\""), std::string::npos);
  EXPECT_EQ(std::count(xml.begin(), xml.end(), '\n'), 3 + 1 + 20 + 2 + 1);
}

}  // namespace
}  // namespace lc
