// bridge_bench: env steps per second seen by a client of traci_bridge, with the scripted controller
// of the TraCI reference loop (speed keeping towards 15 m/s, braking when close, a lane change every
// 15th decision). Episodes are reset with the same seed, so every episode has the same traffic.
// Prints: bridge_steps_per_s=<incl. resets> step_only_steps_per_s=<excl. resets> steps=<n> resets=<n>
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <iostream>

#include "env_client.hpp"

int main(int argc, char** argv) {
  std::string host = "127.0.0.1";
  int port = 9100;
  long steps = 3000;
  lc::ResetParams reset;
  CLI::App app{"bridge_bench: client-side env steps/s through traci_bridge"};
  app.add_option("--host", host, "bridge host")->capture_default_str();
  app.add_option("--port", port, "bridge port")->capture_default_str();
  app.add_option("--steps", steps, "env steps to time")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--seed", reset.seed, "episode seed (all episodes)")->capture_default_str();
  app.add_option("--density", reset.density_veh_per_km, "vehicles per km per lane")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  using clock = std::chrono::steady_clock;
  try {
    lc::EnvClient client;
    client.connect(host, port);
    client.hello("bridge_bench");
    long resets = 0, decisions = 0, collisions = 0;
    double reset_s = 0.0;
    const auto t0 = clock::now();
    auto tr = clock::now();
    lc::StepResult obs = client.reset(reset);
    reset_s += std::chrono::duration<double>(clock::now() - tr).count();
    for (long k = 0; k < steps; ++k) {
      if (obs.terminated || obs.truncated) {
        tr = clock::now();
        obs = client.reset(reset);
        reset_s += std::chrono::duration<double>(clock::now() - tr).count();
        ++resets;
      }
      const double v = obs.state[lc::kVEgo];
      const double accel = std::clamp(0.5 * (15.0 - v) - (obs.state[lc::kDF0] < 15.0 ? 3.0 : 0.0), lc::kAccelMinMps2,
                                      lc::kAccelMaxMps2);
      int lane_change = lc::kKeepLane;
      if (obs.lane_change_allowed && (decisions++ % 15) == 7) lane_change = lc::kChangeLane;
      obs = client.step(lc::Action{accel, lane_change});
      if (obs.collided) ++collisions;
    }
    const double total_s = std::chrono::duration<double>(clock::now() - t0).count();
    client.close();
    std::cout << fmt::format("bridge_steps_per_s={:.1f} step_only_steps_per_s={:.1f} steps={} resets={} "
                             "mean_reset_ms={:.2f} collisions={}\n",
                             static_cast<double>(steps) / total_s, static_cast<double>(steps) / (total_s - reset_s),
                             steps, resets, 1000.0 * reset_s / static_cast<double>(resets + 1), collisions);
  } catch (const std::exception& e) {
    std::cerr << "bridge_bench: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
