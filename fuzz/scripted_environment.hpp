// An in-process lane-change Environment for fuzzing the bridge: deterministic plausible results from the
// reset parameters and the actions, and failures like SUMO's (EnvError sumo_error, or a libtraci-style
// std::runtime_error) at fixed points, so every input replays the same way.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include "environment.hpp"
#include "fuzz_check.hpp"

namespace lc::fuzz {

class ScriptedEnvironment final : public Environment {
 public:
  // Properties of the scripted scenario (the real scenario's values).
  EnvSpec spec() const override {
    EnvSpec s;
    s.sumo_version = "scripted SUMO";
    s.bridge_version = "fuzz";
    return s;
  }

  // Starts an episode; seeds 7 and 11 mod 13 fail like a SUMO that cannot load the episode.
  StepResult reset(const ResetParams& params) override {
    running_ = false;
    if (params.seed % 13 == 7) throw EnvError("sumo_error", "scripted: SUMO could not load the episode");
    if (params.seed % 13 == 11) throw std::runtime_error("tcpip::Socket::recvAndCheck @ recv: peer shutdown");
    seed_ = params.seed;
    step_ = 0;
    limit_steps_ = static_cast<int>(std::min(60.0, std::ceil(params.time_limit_s / kStepLengthS)));
    density_ = params.density_veh_per_km;
    speed_mps_ = 8.0 + static_cast<double>(seed_ % 5);
    accel_mps2_ = 0.0;
    running_ = true;
    StepResult r = observe();
    r.lane_change_allowed = true;
    return r;
  }

  // One step; a non-finite action must never arrive (the server rejects it first).
  StepResult step(const Action& action) override {
    if (!std::isfinite(action.accel_mps2)) fail("scripted env: a non-finite action reached the env");
    if (action.lane_change != 0 && action.lane_change != 1) fail("scripted env: a lane_change other than 0 or 1 reached the env");
    if (!running_) fail("scripted env: a step without a running episode reached the env");
    if ((seed_ + static_cast<std::uint64_t>(step_)) % 29 == 28) {
      running_ = false;
      throw EnvError("sumo_error", "scripted: connection to SUMO lost");
    }
    ++step_;
    const bool decision = (step_ - 1) % kDecisionPeriodSteps == 0;
    const double a = std::clamp(action.accel_mps2, kAccelMinMps2, kAccelMaxMps2);
    const double previous_accel = accel_mps2_;
    speed_mps_ = std::max(0.0, speed_mps_ + a * kStepLengthS);
    accel_mps2_ = a;
    StepResult r = observe();
    r.accel_commanded_mps2 = action.accel_mps2;
    r.accel_executed_mps2 = a;
    r.lane_change_commanded = decision ? action.lane_change : 0;
    r.lane_change_executed = decision && action.lane_change == 1;
    if (r.lane_change_executed) lane_ = 1 - lane_;
    r.ego_lane = lane_;
    r.terms.r_lc = r.lane_change_executed ? -0.1 : 0.0;
    r.terms.r_jerk = -0.005 * std::abs(a - previous_accel);
    r.collided = r.lane_change_executed && seed_ % 3 == 0 && density_ > 10;
    r.terms.r_collision = r.collided ? -200.0 : 0.0;
    r.reward = r.terms.total();
    r.terminated = r.collided;
    r.truncated = !r.terminated && step_ >= limit_steps_;
    r.lane_change_allowed = step_ % kDecisionPeriodSteps == 0;
    if (r.terminated || r.truncated) running_ = false;
    return r;
  }

 private:
  StepResult observe() const {
    StepResult r;
    for (int i = 0; i < kStateDim; ++i) r.state[i] = static_cast<double>((seed_ + 3 * i) % 17);
    r.state[kVEgo] = speed_mps_;
    r.state[kAEgo] = accel_mps2_;
    r.ttc_leader_s = seed_ % 2 ? 3.5 : std::numeric_limits<double>::infinity();
    r.ttc_follower_s = std::numeric_limits<double>::infinity();
    r.cost = r.ttc_leader_s < 2.7 ? 1.0 : 0.0;
    r.ego_speed_mps = speed_mps_;
    r.ego_pos_m = 10.0 + speed_mps_ * kStepLengthS * step_;
    r.sim_time_s = kStepLengthS * step_;
    r.episode_step = step_;
    r.ego_lane = lane_;
    return r;
  }

  std::uint64_t seed_ = 0;    // seed of the running episode
  int step_ = 0;              // steps since reset
  int limit_steps_ = 60;      // steps until truncated
  int lane_ = 0;              // ego lane index
  double density_ = 15.0;     // density of the episode, veh/km
  double speed_mps_ = 8.0;    // ego speed, m/s
  double accel_mps2_ = 0.0;   // ego acceleration, m/s^2
  bool running_ = false;      // an episode is running
};

}  // namespace lc::fuzz
