// bridge_bench: env steps per second seen by a client of traci_bridge, with the scripted controller
// of the TraCI reference loop (speed keeping towards 15 m/s, braking when close, a lane change every
// 15th decision). Episodes are reset with the same seed, so every episode has the same traffic.
// Prints: bridge_steps_per_s=<incl. resets> step_only_steps_per_s=<excl. resets> steps=<n> resets=<n>
// --trace FILE writes each step's state and cost (as traci_env_loop.py --trace, to compare the two).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>

#include "env_client.hpp"
#include "scripted_loop.hpp"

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
  std::string trace_path;
  app.add_option("--trace", trace_path, "write each step's state and cost to this file (one line per step)");
  CLI11_PARSE(app, argc, argv);

  try {
    lc::EnvClient client;
    client.connect(host, port);
    client.hello("bridge_bench");
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> trace(nullptr, &std::fclose);
    if (!trace_path.empty()) {
      trace.reset(std::fopen(trace_path.c_str(), "w"));
      if (!trace) throw std::runtime_error("cannot write the trace file " + trace_path);
    }
    const lc::bench::LoopTiming t = lc::bench::run_scripted_loop(client, reset, steps, trace.get());
    client.close();
    std::cout << fmt::format("bridge_steps_per_s={:.1f} step_only_steps_per_s={:.1f} steps={} resets={} "
                             "mean_reset_ms={:.2f} collisions={}\n",
                             static_cast<double>(t.steps) / t.total_s, static_cast<double>(t.steps) / (t.total_s - t.reset_s),
                             t.steps, t.resets, 1000.0 * t.reset_s / static_cast<double>(t.resets + 1), t.collisions);
  } catch (const std::exception& e) {
    std::cerr << "bridge_bench: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
