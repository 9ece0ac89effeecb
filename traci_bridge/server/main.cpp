// traci_bridge: connects to a running SUMO over TraCI and serves the lane-change environment on a
// TCP port (PROTOCOL.md). Reconnects to SUMO on the next reset after SUMO died. Stops cleanly on
// SIGINT/SIGTERM, also while a reset waits for SUMO to come back. With --heartbeat-file it publishes
// what it is doing twice a second, for the supervisors that restart a hung bridge or a hung SUMO.
#include <CLI/CLI.hpp>
#include <pthread.h>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "bridge_server.hpp"
#include "env/sumo_environment.hpp"
#include "heartbeat.hpp"

#ifndef LC_SUMO_NET_DIR
#define LC_SUMO_NET_DIR "sumo_net"
#endif

int main(int argc, char** argv) {
  std::signal(SIGPIPE, SIG_IGN);  // a dead peer (client or SUMO) must give an error, not kill the bridge
  lc::SumoEnvConfig env_config;
  env_config.sumocfg_path = std::string(LC_SUMO_NET_DIR) + "/lane_change.sumocfg";
  lc::BridgeServerOptions server_options;
  lc::HeartbeatOptions heartbeat_options;
  std::string log_level = "info";

  CLI::App app{"traci_bridge: the lane-change RL environment over a running SUMO, served on a TCP port"};
  app.add_option("--sumo-host", env_config.sumo_host, "host of the running SUMO's TraCI server")
      ->capture_default_str();
  app.add_option("--sumo-port", env_config.sumo_port, "SUMO's TraCI port (its --remote-port)")
      ->capture_default_str()
      ->check(CLI::Range(1, 65535));
  app.add_option("--port", server_options.port, "TCP port to serve clients on (0: any free port)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  app.add_option("--bind", server_options.bind_address, "interface to listen on")->capture_default_str();
  app.add_option("--sumocfg", env_config.sumocfg_path, "scenario config, loaded again on every reset")
      ->capture_default_str()
      ->check(CLI::ExistingFile);
  app.add_flag("--sublane", env_config.sublane, "sublane model: --lateral-resolution 0.8 (lane changes take time)");
  app.add_option("--work-dir", env_config.work_dir,
                 "directory for per-episode route files (default: $TMPDIR/traci_bridge_<port>)");
  app.add_option("--sumo-arg", env_config.extra_sumo_args,
                 "extra SUMO option appended on every reset's load (repeat it; e.g. --sumo-arg=--xml-validation "
                 "--sumo-arg=never)");
  app.add_flag("--gui-view", env_config.gui_view,
               "SUMO is sumo-gui: after each reset its view follows the ego; the ego turns orange while the TTC "
               "cost is 1 and gets a cyan ring on an executed lane change (no GUI calls without this flag)");
  app.add_option("--gui-view-width-m", env_config.gui.view_width_m,
                 "with --gui-view: road length visible across the view, centred on the ego, m")
      ->capture_default_str()
      ->check(CLI::Range(5.0, 5000.0));
  app.add_option("--sumo-connect-retries", env_config.connect_retries,
                 "TraCI connection attempts, 1 s apart, before giving up")
      ->capture_default_str()
      ->check(CLI::Range(1, 3600));
  app.add_option("--sumo-reconnect-timeout-s", env_config.reconnect_timeout_s,
                 "after SUMO's connection was lost, the next reset waits this long for SUMO to be back on "
                 "--sumo-port, s")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 86400.0));
  app.add_option("--sumo-log", env_config.sumo_log_path,
                 "SUMO's own log file: its \"Error:\" lines go into sumo_error messages, and the file is named there");
  app.add_option("--heartbeat-file", heartbeat_options.path,
                 "rewrite this file every --heartbeat-interval-s with what the bridge is doing (the call SUMO has not "
                 "answered yet, for how long, and its limit), for launch_scripts/supervise.sh (default: none)");
  app.add_option("--heartbeat-interval-s", heartbeat_options.interval_s, "between two heartbeats, s")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 60.0));
  app.add_option("--sumo-call-limit-s", env_config.sumo_call_limit_s,
                 "a TraCI call (a step, a query) SUMO has not answered within this long makes SUMO count as hung in "
                 "the heartbeat (its supervisor then kills and restarts it), s (0: never)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 86400.0));
  app.add_option("--sumo-load-limit-s", env_config.sumo_load_limit_s,
                 "the same for a reset's load and the first step after it, where SUMO reads the scenario, s (0: never)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 86400.0));
  app.add_option("--sumo-connect-limit-s", env_config.sumo_connect_limit_s,
                 "a running SUMO that refuses the bridge's (re)connection this long counts as hung, s (0: never)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 86400.0));
  app.add_option("--idle-timeout-s", server_options.idle_timeout_s,
                 "drop a client that sends nothing for this long, s (0: never)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->capture_default_str()
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  bool check_args = false;
  app.add_flag("--check-args", check_args, "check the options and exit (status 0 when they are valid)");
  CLI11_PARSE(app, argc, argv);
  if (check_args) return 0;

  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("[%H:%M:%S.%e] [traci_bridge] [%l] %v");
  if (env_config.work_dir.empty()) {
    const char* tmp = std::getenv("TMPDIR");
    env_config.work_dir = std::string(tmp && *tmp ? tmp : "/tmp") + "/traci_bridge_" +
                          std::to_string(server_options.port);
  }

  // SIGINT/SIGTERM are taken by a thread of their own (blocked everywhere else), so that they also stop
  // a reset that is waiting for SUMO, which blocks the server's event loop.
  static sigset_t stop_signals;  // static: the detached signal thread may outlive main()'s frame
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  // Started before connecting: a bridge waiting for SUMO is alive, and says so.
  const lc::HeartbeatWriter heartbeat(heartbeat_options, lc::BridgeActivity::instance());
  if (!heartbeat_options.path.empty())
    spdlog::info("heartbeat every {} s to {}", heartbeat_options.interval_s, heartbeat_options.path);
  lc::SumoEnvironment env(env_config);
  std::atomic<lc::BridgeServer*> running_server{nullptr};
  std::thread([&env, &running_server] {
    int signal_number = 0;
    if (sigwait(&stop_signals, &signal_number) != 0) return;
    spdlog::info("signal {} received: stopping", signal_number);
    env.request_stop();
    if (lc::BridgeServer* server = running_server.load()) {
      server->stop();
    } else {
      std::_Exit(128 + signal_number);  // still connecting to SUMO: nothing to save
    }
  }).detach();
  try {
    spdlog::info("connecting to SUMO at {}:{}", env_config.sumo_host, env_config.sumo_port);
    env.connect();
  } catch (const std::exception& e) {
    const std::string where = env_config.sumo_host + ":" + std::to_string(env_config.sumo_port);
    if (std::string(e.what()).find(where) != std::string::npos)
      spdlog::error("{}", e.what());
    else
      spdlog::error("cannot connect to SUMO at {}: {}", where, e.what());
    return 1;
  }
  try {
    lc::BridgeServer server(env, server_options);
    running_server = &server;
    const lc::EnvSpec spec = env.spec();
    spdlog::info("serving {} (sublane={}, sumocfg {}) on {}:{}", spec.sumo_version, spec.sublane,
                 env_config.sumocfg_path, server_options.bind_address, server.port());
    if (env_config.gui_view)
      spdlog::info("gui view on: {} follows the ego, {} m of road across", env_config.gui.view_id,
                   env_config.gui.view_width_m);
    server.run();
    running_server = nullptr;
    const auto stats = server.stats();
    spdlog::info("stopped: {} clients served, {} rejected busy, {} requests, {} error replies", stats.clients_served,
                 stats.clients_rejected, stats.requests, stats.error_replies);
  } catch (const std::exception& e) {
    running_server = nullptr;
    spdlog::error("{}", e.what());
    env.close();
    return 1;
  }
  env.close();
  return 0;
}
