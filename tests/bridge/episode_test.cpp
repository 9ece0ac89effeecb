// Episode set-up and end: density at reset, determinism, crash, truncation, sublane mode.
#include <libsumo/libtraci.h>

#include <algorithm>
#include <cmath>

#include "episode_layout.hpp"
#include "sumo_env_fixture.hpp"

namespace lc::test {
namespace {

class EpisodeTest : public SumoEnvTest {};

bool ego_in_simulation() {
  const auto ids = libtraci::Vehicle::getIDList();
  return std::find(ids.begin(), ids.end(), "ego") != ids.end();
}

TEST_F(EpisodeTest, DensityAtResetIsWhatWasAsked) {
  start();
  for (const auto& [density, per_lane] : {std::pair{10.0, true}, {15.0, true}, {18.0, true}, {15.0, false}}) {
    ResetParams p = params(9, density);
    p.density_per_lane = per_lane;
    const StepResult r = env->reset(p);
    const int expected = traffic_count(p, LayoutConfig{});
    EXPECT_EQ(expected, per_lane ? 2 * std::lround(density) : std::lround(density));
    EXPECT_EQ(libtraci::Vehicle::getIDCount(), expected + 1) << density << " per_lane=" << per_lane;
    const int lane0 = libtraci::Lane::getLastStepVehicleNumber("road_0");
    const int lane1 = libtraci::Lane::getLastStepVehicleNumber("road_1");
    EXPECT_EQ(lane0 + lane1, expected + 1);
    if (per_lane) {
      EXPECT_EQ(lane0 - (r.ego_lane == 0 ? 1 : 0), std::lround(density));
      EXPECT_EQ(lane1 - (r.ego_lane == 1 ? 1 : 0), std::lround(density));
    }
    // The 50 m buffer around the ego's start is free on both lanes.
    for (int gap : {kDF1, kDR1, kDF0, kDR0}) EXPECT_GE(r.state[gap], 50.0 - 1e-9) << kStateNames[gap];
    EXPECT_NEAR(r.ego_speed_mps, 8.33, 1e-9);
    EXPECT_NEAR(r.ego_pos_m, 100.0, 1e-9);
  }
}

std::vector<std::array<double, kStateDim + 3>> run_episode(SumoEnvironment& env, std::uint64_t seed) {
  ResetParams p;
  p.seed = seed;
  p.density_veh_per_km = 15.0;
  StepResult r = env.reset(p);
  std::vector<std::array<double, kStateDim + 3>> trajectory;
  for (int k = 0; k < 120 && !r.terminated && !r.truncated; ++k) {
    Action a;
    a.accel_mps2 = std::sin(0.1 * k) * 2.0;
    a.lane_change = (k % 30 == 0) ? kChangeLane : kKeepLane;
    r = env.step(a);
    std::array<double, kStateDim + 3> row{};
    std::copy(r.state.begin(), r.state.end(), row.begin());
    row[kStateDim] = r.ego_pos_m;
    row[kStateDim + 1] = r.reward;
    row[kStateDim + 2] = static_cast<double>(libtraci::Vehicle::getIDCount());
    trajectory.push_back(row);
  }
  return trajectory;
}

TEST_F(EpisodeTest, SameSeedSameTrajectoryBitForBitOtherSeedDifferent) {
  start();
  const auto a = run_episode(*env, 11);
  const auto b = run_episode(*env, 11);
  const auto c = run_episode(*env, 12);
  ASSERT_EQ(a.size(), 120u);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k], b[k]) << "step " << k + 1;
  EXPECT_NE(a, c);
}

TEST_F(EpisodeTest, SameSeedSameTrajectoryInANewSumoProcess) {
  start();
  const auto a = run_episode(*env, 21);
  env->close();
  env.reset();
  sumo.reset();
  start();
  const auto b = run_episode(*env, 21);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k], b[k]) << "step " << k + 1;
}

TEST_F(EpisodeTest, ForcedCrashTerminatesOnTheStepSumoRegistersIt) {
  start();
  StepResult r = env->reset(params(5, 15.0));
  const auto [leader, distance] = libtraci::Vehicle::getLeader("ego", 1000.0);
  ASSERT_FALSE(leader.empty());
  libtraci::Vehicle::setSpeed(leader, 2.0);  // a slow leader
  double last_gap = r.state[kDF0];
  int steps = 0;
  while (!r.terminated && !r.truncated && steps < 300) {
    ASSERT_TRUE(ego_in_simulation()) << "before step " << steps + 1;
    r = env->step(Action{5.0, kKeepLane});
    ++steps;
    const auto colliding = libtraci::Simulation::getCollidingVehiclesIDList();
    const bool sumo_says = std::find(colliding.begin(), colliding.end(), "ego") != colliding.end();
    ASSERT_EQ(r.collided, sumo_says) << "step " << steps;
    if (!r.collided) {
      EXPECT_EQ(r.terms.r_collision, 0.0);
      last_gap = r.state[kDF0];
    }
  }
  ASSERT_TRUE(r.terminated) << "no collision in " << steps << " steps";
  EXPECT_TRUE(r.collided);
  EXPECT_FALSE(r.truncated);
  EXPECT_TRUE(ego_in_simulation());
  EXPECT_EQ(r.terms.r_collision, -200.0);
  EXPECT_NEAR(r.reward, r.terms.total(), 1e-12);
  EXPECT_LE(r.state[kDF0], 0.0);  // contact: the bodies touch or overlap
  EXPECT_GT(last_gap, 0.0);       // and did not on the step before
  try {
    env->step(Action{0.0, kKeepLane});
    FAIL() << "step after termination must fail";
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "not_reset");
  }
}

TEST_F(EpisodeTest, TruncatedAtTheRoadEnd) {
  start();
  StepResult r = env->reset(params(1, 0.0));
  int steps = 0;
  while (!r.terminated && !r.truncated && steps < 400) {
    r = env->step(Action{5.0, kKeepLane});
    ++steps;
  }
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
  EXPECT_GE(r.ego_pos_m, 990.0);
  EXPECT_LT(r.ego_pos_m, 1000.0);
  EXPECT_THROW(env->step(Action{}), EnvError);
}

TEST_F(EpisodeTest, TruncatedAtTheTimeLimit) {
  start();
  ResetParams p = params(1, 10.0);
  p.time_limit_s = 2.0;
  StepResult r = env->reset(p);
  const double t0 = r.sim_time_s;
  for (int k = 1; k <= 20; ++k) {
    r = env->step(Action{0.0, kKeepLane});
    EXPECT_EQ(r.episode_step, k);
    EXPECT_NEAR(r.sim_time_s - t0, 0.1 * k, 1e-9);
    EXPECT_EQ(r.truncated, k == 20) << k;
  }
  // A new reset starts over.
  r = env->reset(p);
  EXPECT_EQ(r.episode_step, 0);
  EXPECT_FALSE(r.truncated);
  EXPECT_NO_THROW(env->step(Action{}));
}

TEST_F(EpisodeTest, SublaneModeResetsAndSteps) {
  start(/*sublane=*/true);
  StepResult r = env->reset(params(2, 15.0));
  const int lane = r.ego_lane;
  int changed_at = -1;
  for (int k = 0; k < 40 && !r.terminated && !r.truncated; ++k) {
    r = env->step(Action{0.5, k == 0 ? kChangeLane : kKeepLane});
    for (double x : r.state) ASSERT_TRUE(std::isfinite(x));
    if (r.lane_change_executed && changed_at < 0) changed_at = k + 1;
  }
  EXPECT_GT(changed_at, 0) << "the commanded lane change did not happen in 4 s";
  EXPECT_NE(r.ego_lane, lane);
  EXPECT_TRUE(env->spec().sublane);
}

}  // namespace
}  // namespace lc::test
