// env_direct_bench: steps per second of lc::SumoEnvironment called in process (no bridge socket), with
// the same scripted controller as bridge_bench; the difference to bridge_bench is the socket's cost.
// Prints: env_direct_steps_per_s=<incl. resets> step_only_steps_per_s=<excl. resets> steps=<n> resets=<n>
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <iostream>

#include "env/sumo_environment.hpp"

int main(int argc, char** argv) {
  lc::SumoEnvConfig config;
  config.sumocfg_path = std::string(LC_SUMO_NET_DIR) + "/lane_change.sumocfg";
  long steps = 3000;
  lc::ResetParams reset;
  CLI::App app{"env_direct_bench: SumoEnvironment steps/s without the bridge socket"};
  app.add_option("--sumo-port", config.sumo_port, "port of a running sumo")->required();
  app.add_option("--work-dir", config.work_dir, "route file directory")->required();
  app.add_option("--steps", steps, "env steps to time")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--seed", reset.seed, "episode seed (all episodes)")->capture_default_str();
  app.add_option("--density", reset.density_veh_per_km, "vehicles per km per lane")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGPIPE, SIG_IGN);

  using clock = std::chrono::steady_clock;
  try {
    lc::SumoEnvironment env(config);
    env.connect();
    long resets = 0, decisions = 0;
    double reset_s = 0.0;
    const auto t0 = clock::now();
    auto tr = clock::now();
    lc::StepResult obs = env.reset(reset);
    reset_s += std::chrono::duration<double>(clock::now() - tr).count();
    for (long k = 0; k < steps; ++k) {
      if (obs.terminated || obs.truncated) {
        tr = clock::now();
        obs = env.reset(reset);
        reset_s += std::chrono::duration<double>(clock::now() - tr).count();
        ++resets;
      }
      const double v = obs.state[lc::kVEgo];
      const double accel = std::clamp(0.5 * (15.0 - v) - (obs.state[lc::kDF0] < 15.0 ? 3.0 : 0.0), lc::kAccelMinMps2,
                                      lc::kAccelMaxMps2);
      int lane_change = lc::kKeepLane;
      if (obs.lane_change_allowed && (decisions++ % 15) == 7) lane_change = lc::kChangeLane;
      obs = env.step(lc::Action{accel, lane_change});
    }
    const double total_s = std::chrono::duration<double>(clock::now() - t0).count();
    env.close();
    std::cout << fmt::format("env_direct_steps_per_s={:.1f} step_only_steps_per_s={:.1f} steps={} resets={} "
                             "mean_reset_ms={:.2f}\n",
                             static_cast<double>(steps) / total_s, static_cast<double>(steps) / (total_s - reset_s),
                             steps, resets, 1000.0 * reset_s / static_cast<double>(resets + 1));
  } catch (const std::exception& e) {
    std::cerr << "env_direct_bench: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
