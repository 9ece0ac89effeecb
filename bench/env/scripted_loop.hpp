// The benchmark's timed loop, shared by bridge_bench (EnvClient) and env_direct_bench (SumoEnvironment):
// the scripted controller of the TraCI reference loop (speed keeping towards 15 m/s, -3 m/s^2 when the
// leader is under 15 m, a lane change every 15th decision), every episode reset with the same parameters.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "env_types.hpp"

namespace lc::bench {

// What the loop measured.
struct LoopTiming {
  long steps = 0;        // env steps timed
  long resets = 0;       // resets after the first
  long collisions = 0;   // steps with the ego in a collision
  double total_s = 0.0;  // wall time of the whole loop, s
  double reset_s = 0.0;  // wall time spent in resets (first one included), s
};

// Runs `steps` env steps on env (anything with reset(ResetParams) and step(Action)) and times them; with
// trace, writes each step's state and cost to it, one line per step (as traci_env_loop.py --trace).
template <class Env>
LoopTiming run_scripted_loop(Env& env, const ResetParams& reset, long steps, std::FILE* trace = nullptr) {
  using clock = std::chrono::steady_clock;
  auto seconds_since = [](clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); };
  LoopTiming out;
  out.steps = steps;
  long decisions = 0;
  const auto t0 = clock::now();
  auto tr = clock::now();
  StepResult obs = env.reset(reset);
  out.reset_s += seconds_since(tr);
  for (long k = 0; k < steps; ++k) {
    if (obs.terminated || obs.truncated) {
      tr = clock::now();
      obs = env.reset(reset);
      out.reset_s += seconds_since(tr);
      ++out.resets;
    }
    const double v = obs.state[kVEgo];
    const double accel =
        std::clamp(0.5 * (15.0 - v) - (obs.state[kDF0] < 15.0 ? 3.0 : 0.0), kAccelMinMps2, kAccelMaxMps2);
    int lane_change = kKeepLane;
    if (obs.lane_change_allowed && (decisions++ % 15) == 7) lane_change = kChangeLane;
    obs = env.step(Action{accel, lane_change});
    if (obs.collided) ++out.collisions;
    if (trace != nullptr) {
      for (const double x : obs.state) std::fprintf(trace, "%.6g ", x);
      std::fprintf(trace, "%d\n", obs.cost > 0.5 ? 1 : 0);
    }
  }
  out.total_s = seconds_since(t0);
  return out;
}

}  // namespace lc::bench
