// env_direct_bench: steps per second of lc::SumoEnvironment called in process (no bridge socket), with
// the same scripted controller as bridge_bench; the difference to bridge_bench is the socket's cost.
// Prints: env_direct_steps_per_s=<incl. resets> step_only_steps_per_s=<excl. resets> steps=<n> resets=<n>
// --print-sumo-seed prints only the SUMO --seed the episode of --seed / --density loads with (no SUMO needed:
// bench/env/run.sh gives the reference loop's sumocfg the same seed, so that its traffic is the same).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <csignal>
#include <iostream>

#include "env/episode_layout.hpp"
#include "env/sumo_environment.hpp"
#include "scripted_loop.hpp"

int main(int argc, char** argv) {
  lc::SumoEnvConfig config;
  config.sumocfg_path = std::string(LC_SUMO_NET_DIR) + "/lane_change.sumocfg";
  long steps = 3000;
  lc::ResetParams reset;
  CLI::App app{"env_direct_bench: SumoEnvironment steps/s without the bridge socket"};
  bool print_sumo_seed = false;
  app.add_option("--sumo-port", config.sumo_port, "port of a running sumo (required unless --print-sumo-seed)");
  app.add_option("--work-dir", config.work_dir, "route file directory (required unless --print-sumo-seed)");
  app.add_flag("--print-sumo-seed", print_sumo_seed, "print the episode's SUMO --seed and exit");
  app.add_option("--steps", steps, "env steps to time")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--seed", reset.seed, "episode seed (all episodes)")->capture_default_str();
  app.add_option("--density", reset.density_veh_per_km, "vehicles per km per lane")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  std::signal(SIGPIPE, SIG_IGN);
  if (print_sumo_seed) {
    try {
      std::cout << lc::make_episode_layout(reset, config.layout).sumo_seed << '\n';
    } catch (const std::exception& e) {
      std::cerr << "env_direct_bench: " << e.what() << '\n';
      return 1;
    }
    return 0;
  }
  if (app.count("--sumo-port") == 0 || config.work_dir.empty()) {
    std::cerr << "env_direct_bench: --sumo-port and --work-dir are required (unless --print-sumo-seed)\n";
    return 2;
  }

  try {
    lc::SumoEnvironment env(config);
    env.connect();
    const lc::bench::LoopTiming t = lc::bench::run_scripted_loop(env, reset, steps);
    env.close();
    std::cout << fmt::format("env_direct_steps_per_s={:.1f} step_only_steps_per_s={:.1f} steps={} resets={} "
                             "mean_reset_ms={:.2f}\n",
                             static_cast<double>(t.steps) / t.total_s, static_cast<double>(t.steps) / (t.total_s - t.reset_s),
                             t.steps, t.resets, 1000.0 * t.reset_s / static_cast<double>(t.resets + 1));
  } catch (const std::exception& e) {
    std::cerr << "env_direct_bench: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
