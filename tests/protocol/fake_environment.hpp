// A scripted lane-change Environment for protocol tests: deterministic, counts its calls, episodes
// end after a fixed number of steps, can be told to fail like a dead SUMO.
#pragma once

#include <atomic>
#include <cmath>

#include "environment.hpp"

namespace lc::test {

class FakeEnvironment final : public Environment {
 public:
  std::atomic<int> resets{0};                 // reset calls
  std::atomic<int> steps{0};                  // step calls that reached the env
  std::atomic<bool> saw_non_finite{false};    // a non-finite action reached the env (must never happen)
  std::atomic<bool> fail_next_step{false};    // the next step throws like a dead SUMO
  int episode_steps = 5;                      // steps until truncated
  double last_accel_mps2 = 0.0;               // last accel received
  int last_lane_change = 0;                   // last lane change received

  EnvSpec spec() const override {
    EnvSpec s;
    s.sumo_version = "fake SUMO";
    s.bridge_version = "test";
    return s;
  }

  StepResult reset(const ResetParams& params) override {
    ++resets;
    step_in_episode_ = 0;
    seed_ = params.seed;
    StepResult r;
    r.state.fill(static_cast<double>(params.seed));
    r.state[kVEgo] = 8.33;
    r.ego_speed_mps = 8.33;
    r.lane_change_allowed = true;
    return r;
  }

  StepResult step(const Action& action) override {
    if (!std::isfinite(action.accel_mps2)) saw_non_finite = true;
    if (fail_next_step.exchange(false)) throw EnvError("sumo_error", "tcpip::Socket::recvAndCheck @ recv: peer shutdown");
    ++steps;
    ++step_in_episode_;
    last_accel_mps2 = action.accel_mps2;
    last_lane_change = action.lane_change;
    StepResult r;
    r.state.fill(static_cast<double>(seed_));
    r.state[kAEgo] = action.accel_mps2;
    r.accel_commanded_mps2 = action.accel_mps2;
    r.accel_executed_mps2 = action.accel_mps2;
    r.lane_change_commanded = action.lane_change;
    r.terms.r_jerk = -0.005 * std::abs(action.accel_mps2);
    r.reward = r.terms.total();
    r.ttc_leader_s = 3.5;
    r.episode_step = step_in_episode_;
    r.sim_time_s = 0.1 * step_in_episode_;
    r.truncated = step_in_episode_ >= episode_steps;
    r.lane_change_allowed = step_in_episode_ % kDecisionPeriodSteps == 0;
    return r;
  }

 private:
  int step_in_episode_ = 0;   // steps since reset
  std::uint64_t seed_ = 0;    // seed of the running episode
};

}  // namespace lc::test
