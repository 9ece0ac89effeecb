// rollout: drives episodes on a traci_bridge with a scripted controller and writes a per-step CSV.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include "controller.hpp"
#include "env_client.hpp"
#include "episode_summary.hpp"
#include "step_csv.hpp"

namespace {

// Splits "host:port"; throws std::invalid_argument naming the text if it is not of that form.
std::pair<std::string, int> parse_host_port(const std::string& text) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw std::invalid_argument("--bridge must be host:port (got \"" + text + "\")");
  int port = 0;
  try {
    port = std::stoi(text.substr(colon + 1));
  } catch (const std::exception&) {
    throw std::invalid_argument("--bridge port is not a number (got \"" + text + "\")");
  }
  if (port < 1 || port > 65535) throw std::invalid_argument("--bridge port out of range (got \"" + text + "\")");
  return {text.substr(0, colon), port};
}

// Connects, retrying on connection errors until timeout_s has passed.
void connect_with_retry(lc::EnvClient& client, const std::string& host, int port, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    try {
      client.connect(host, port);
      return;
    } catch (const lc::EnvError& e) {
      if (e.code != "connection" || std::chrono::steady_clock::now() >= deadline) throw;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string bridge = "127.0.0.1:9100";
  int episodes = 3;
  std::string controller_name = "random";
  double constant_accel_mps2 = 0.0;
  double lane_change_prob = 0.5;
  lc::ResetParams reset;
  std::string out_path = "runs/rollout/steps.csv";
  double connect_timeout_s = 10.0;
  long max_steps = 0;

  CLI::App app{"rollout: run episodes on a traci_bridge with a scripted controller, write a per-step CSV"};
  app.add_option("--bridge", bridge, "bridge address host:port")->capture_default_str();
  app.add_option("--episodes", episodes, "number of episodes")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--controller", controller_name,
                 "random (uniform accel, random lane-change decisions), constant (--accel, keep lane), "
                 "sumo (SUMO's own driver)")
      ->capture_default_str()
      ->check(CLI::IsMember({"random", "constant", "sumo"}));
  app.add_option("--accel", constant_accel_mps2, "acceleration of the constant controller, m/s^2")
      ->capture_default_str()
      ->check(CLI::Range(lc::kAccelMinMps2, lc::kAccelMaxMps2));
  app.add_option("--lane-change-prob", lane_change_prob,
                 "random controller: probability of a lane change on a decision step")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--density", reset.density_veh_per_km, "traffic density, vehicles per km (per lane)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 200.0));
  app.add_option("--seed", reset.seed, "seed of episode 0; episode i uses seed + i")->capture_default_str();
  app.add_option("--time-limit", reset.time_limit_s, "episode time limit, s")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--max-steps", max_steps, "stop an episode after this many steps (0: run to its end)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--out", out_path, "per-step CSV (directories are created)")->capture_default_str();
  app.add_option("--connect-timeout", connect_timeout_s, "keep trying to reach the bridge this long, s")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);

  try {
    const auto [host, port] = parse_host_port(bridge);
    auto controller = lc::make_controller(controller_name, constant_accel_mps2, lane_change_prob);
    reset.ego_driver = controller->ego_driver();

    const std::filesystem::path out_file(out_path);
    if (out_file.has_parent_path()) std::filesystem::create_directories(out_file.parent_path());
    std::ofstream csv(out_file);
    if (!csv) throw std::runtime_error("cannot write " + out_path);
    csv << lc::step_csv_header() << '\n';

    lc::EnvClient client;
    connect_with_retry(client, host, port, connect_timeout_s);
    const lc::EnvSpec spec = client.hello("rollout");
    std::cout << fmt::format("rollout: bridge {} ({}, bridge {}, sublane={}), controller {}, density {} veh/km, "
                             "{} episodes from seed {}\n",
                             client.address(), spec.sumo_version, spec.bridge_version, spec.sublane, controller_name,
                             reset.density_veh_per_km, episodes, reset.seed);

    lc::RolloutTotals totals;
    const std::uint64_t first_seed = reset.seed;
    const auto t0 = std::chrono::steady_clock::now();
    for (int episode = 0; episode < episodes; ++episode) {
      lc::ResetParams params = reset;
      params.seed = first_seed + static_cast<std::uint64_t>(episode);
      controller->start_episode(params.seed);
      lc::StepResult obs = client.reset(params);
      csv << lc::step_csv_row(episode, params.seed, lc::Action{0.0, 0}, obs) << '\n';
      lc::EpisodeSummary summary;
      while (!obs.terminated && !obs.truncated && (max_steps == 0 || summary.steps < max_steps)) {
        const lc::Action action = controller->act(obs);
        obs = client.step(action);
        summary.add(obs);
        csv << lc::step_csv_row(episode, params.seed, action, obs) << '\n';
      }
      totals.add(summary);
      std::cout << fmt::format("episode {} seed {}: {}\n", episode, params.seed, summary.line());
    }
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    client.close();
    csv.close();
    if (!csv) throw std::runtime_error("writing " + out_path + " failed");
    std::cout << totals.line(wall_s) << '\n' << "rollout: per-step CSV written to " << out_path << '\n';
  } catch (const lc::EnvError& e) {
    std::cerr << "rollout: error (" << e.code << "): " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "rollout: error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
