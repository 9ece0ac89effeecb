// ResetParams::ego_lane_change_mode reaches SUMO: with mode 0 a commanded lane change in front of a close
// target-lane follower is executed, with mode 512 (respect the others' speed and brake gaps) SUMO refuses it.
#include <libsumo/libtraci.h>

#include <cstdio>
#include <optional>

#include "sumo_env_fixture.hpp"

namespace lc::test {
namespace {

class LaneChangeModeTest : public SumoEnvTest {};

constexpr int kRespectGapsMode = 512;  // lane-change mode bits 8-9 = 2: TraCI changes respect others' gaps

// A decision state where a change is unsafe only because of the target lane's rear vehicle: it is at most
// half its 1 s headway (plus its 2.5 m minGap) behind the ego, while the target lane's front gap is ample.
bool rear_gap_unsafe(const std::array<double, kStateDim>& s) {
  const bool rear_close = s[kDR1] > 0.5 && s[kDR1] < 2.5 + 0.5 * s[kVR1];
  const bool front_ample = s[kDF1] > 2.5 + 2.0 * s[kVEgo] + 5.0;
  return rear_close && front_ample && s[kVR1] > 3.0;
}

// The scanned episode: its seed, the step index of the decision and the state before it.
struct UnsafeDecision {
  std::uint64_t seed = 0;                     // reset seed
  int step = 0;                               // episode_step before the decision step
  std::array<double, kStateDim> state{};      // observation the decision is taken on
  int lane = 0;                               // ego lane before the decision step
};

TEST_F(LaneChangeModeTest, ModeZeroExecutesAnUnsafeChangeAndMode512RefusesIt) {
  start();
  constexpr double kDensity = 30.0;  // veh/km per lane: close followers are common
  const Action keep{0.0, kKeepLane};
  const Action change{0.0, kChangeLane};

  // Mode 0 (the default): keep the lane until a decision step with an unsafe rear gap, then change.
  std::optional<UnsafeDecision> found;
  StepResult after_zero;
  for (std::uint64_t seed = 1; seed <= 20 && !found; ++seed) {
    ResetParams p = params(seed, kDensity);
    StepResult obs = env->reset(p);
    while (!obs.terminated && !obs.truncated) {
      if (obs.lane_change_allowed && rear_gap_unsafe(obs.state)) {
        found = UnsafeDecision{seed, obs.episode_step, obs.state, obs.ego_lane};
        after_zero = env->step(change);
        break;
      }
      obs = env->step(keep);
    }
  }
  ASSERT_TRUE(found) << "no decision step with a close target-lane follower in seeds 1..20";
  const UnsafeDecision& d = *found;
  std::printf("seed %llu, step %d: d_R1 %.2f m, v_R1 %.2f m/s, d_F1 %.2f m, v_ego %.2f m/s\n",
              static_cast<unsigned long long>(d.seed), d.step, d.state[kDR1], d.state[kVR1], d.state[kDF1],
              d.state[kVEgo]);
  EXPECT_EQ(after_zero.lane_change_commanded, 1);
  EXPECT_TRUE(after_zero.lane_change_executed) << "mode 0 executes every commanded change";
  EXPECT_NE(after_zero.ego_lane, d.lane);

  // Mode 512: the same seed and actions reach the same decision state; SUMO refuses the change.
  ResetParams p = params(d.seed, kDensity);
  p.ego_lane_change_mode = kRespectGapsMode;
  StepResult obs = env->reset(p);
  while (obs.episode_step < d.step) {
    ASSERT_FALSE(obs.terminated || obs.truncated);
    obs = env->step(keep);
  }
  ASSERT_TRUE(obs.lane_change_allowed);
  for (int i = 0; i < kStateDim; ++i) ASSERT_EQ(obs.state[i], d.state[i]) << kStateNames[i] << ": not the same episode";
  const StepResult refused = env->step(change);
  EXPECT_EQ(refused.lane_change_commanded, 1);
  EXPECT_FALSE(refused.lane_change_executed) << "mode 512 refuses a change into a close follower's brake gap";
  EXPECT_EQ(refused.ego_lane, d.lane);
  EXPECT_EQ(libtraci::Vehicle::getLaneIndex("ego"), d.lane);
  EXPECT_EQ(refused.terms.r_lc, after_zero.terms.r_lc) << "r_lc is charged on the decision, executed or not";
  // The request stays active for its 1 s: report when (if at all) SUMO carries it out.
  StepResult later = refused;
  for (int k = 1; k < kDecisionPeriodSteps && !later.terminated && !later.truncated; ++k) {
    later = env->step(keep);
    if (later.lane_change_executed) std::printf("mode 512: executed %d steps after the decision\n", k);
  }
}

TEST_F(LaneChangeModeTest, Mode512CarriesOutARefusedChangeLaterInItsSecondOnceTheGapsAllow) {
  start();
  // Change on every decision step until one is refused there and executed on a later step of its 1 s.
  bool found = false;
  for (std::uint64_t seed = 1; seed <= 10 && !found; ++seed) {
    ResetParams p = params(seed, 30.0);
    p.ego_lane_change_mode = kRespectGapsMode;
    StepResult obs = env->reset(p);
    int refused_lane = -1;   // ego lane of a refused change still requested, or -1
    int steps_since = 0;     // steps since that decision
    while (!obs.terminated && !obs.truncated && !found) {
      const bool decision = obs.lane_change_allowed;
      obs = env->step(Action{0.0, decision ? kChangeLane : kKeepLane});
      if (decision) {
        refused_lane = obs.lane_change_executed ? -1 : obs.ego_lane;
        steps_since = 0;
        continue;
      }
      ++steps_since;
      if (refused_lane >= 0 && obs.lane_change_executed) {
        std::printf("seed %llu: refused at step %d, executed at step %d\n", static_cast<unsigned long long>(seed),
                    obs.episode_step - steps_since, obs.episode_step);
        EXPECT_LT(steps_since, kDecisionPeriodSteps);
        EXPECT_EQ(obs.lane_change_commanded, 0) << "no change was commanded on this step";
        EXPECT_NE(obs.ego_lane, refused_lane);
        EXPECT_EQ(obs.ego_lane, libtraci::Vehicle::getLaneIndex("ego"));
        EXPECT_EQ(obs.terms.r_lc, 0.0) << "r_lc is charged on the decision step only";
        found = true;
      }
    }
  }
  EXPECT_TRUE(found) << "no refused change was carried out later in seeds 1..10";
}

TEST_F(LaneChangeModeTest, Mode512ExecutesASafeChange) {
  start();
  ResetParams p = params(4, 0.0);  // empty road: nothing to respect
  p.ego_lane_change_mode = kRespectGapsMode;
  StepResult r = env->reset(p);
  const int lane = r.ego_lane;
  r = env->step(Action{0.0, kChangeLane});
  EXPECT_TRUE(r.lane_change_executed);
  EXPECT_NE(r.ego_lane, lane);
  EXPECT_EQ(r.ego_lane, libtraci::Vehicle::getLaneIndex("ego"));
  EXPECT_EQ(libtraci::Vehicle::getLaneChangeMode("ego"), kRespectGapsMode);
}

TEST_F(LaneChangeModeTest, DefaultModeIsZeroAndSumoDriverKeepsSumoDefault) {
  start();
  env->reset(params(4, 0.0));
  EXPECT_EQ(libtraci::Vehicle::getLaneChangeMode("ego"), 0);
  ResetParams p = params(4, 0.0, EgoDriver::kSumo);
  p.ego_lane_change_mode = kRespectGapsMode;  // ignored: SUMO's driver keeps SUMO's default mode
  env->reset(p);
  EXPECT_EQ(libtraci::Vehicle::getLaneChangeMode("ego"), 1621);  // SUMO's default lane-change mode
}

TEST_F(LaneChangeModeTest, OutOfRangeModeIsRefusedBeforeSumo) {
  start();
  for (int mode : {-1, 4096}) {
    ResetParams p = params(4, 0.0);
    p.ego_lane_change_mode = mode;
    try {
      env->reset(p);
      ADD_FAILURE() << "mode " << mode << " accepted";
    } catch (const EnvError& e) {
      EXPECT_EQ(e.code, "bad_request");
      EXPECT_NE(std::string(e.what()).find("ego_lane_change_mode " + std::to_string(mode)), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("[0, 4095]"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(env->reset(params(4, 0.0)));  // the environment still serves
}

}  // namespace
}  // namespace lc::test
