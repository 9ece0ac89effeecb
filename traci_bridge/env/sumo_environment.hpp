// SumoEnvironment: the lane-change environment over a running SUMO, through libtraci.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "environment.hpp"
#include "episode_layout.hpp"
#include "gui_view.hpp"

namespace lc {

// How to reach SUMO and how to set up its episodes.
struct SumoEnvConfig {
  std::string sumo_host = "127.0.0.1";  // host of the running SUMO's TraCI server
  int sumo_port = 8813;                 // SUMO's --remote-port
  std::string sumocfg_path;             // sumo_net/lane_change.sumocfg (loaded again on every reset)
  std::string work_dir;                 // where per-episode route files go (created if missing)
  bool sublane = false;                 // true: --lateral-resolution 0.8 on every load
  double missing_gap_m = 200.0;         // gap of an absent vehicle (or one beyond it), m
  int connect_retries = 30;             // connect(): further attempts (1 s apart) before giving up
  double reconnect_timeout_s = 60.0;    // a reset after SUMO's connection was lost waits this long for it, s
  // How long SUMO may take before it counts as hung (published in the heartbeat, BridgeActivity; SUMO's
  // supervisor kills and restarts a hung SUMO; 0: never hung):
  double sumo_call_limit_s = 5.0;       // to answer a TraCI call (a step, a query, the version at connect), s
  double sumo_load_limit_s = 30.0;      // to answer a load and the first step after it (it reads the files), s
  double sumo_connect_limit_s = 20.0;   // to accept a (re)connection the bridge keeps trying while SUMO runs, s
  std::string sumo_log_path;            // SUMO's own log (read for its "Error:" lines, named in errors; "" unknown)
  LayoutConfig layout;                  // road geometry and episode start rules
  double road_end_margin_m = 10.0;      // episode truncated once the ego's front is this close to the end, m
  double context_range_m = 230.0;       // radius of the context subscription (> missing_gap_m + lengths), m
  std::vector<std::string> extra_sumo_args;  // appended to the SUMO arguments on every reset's load
  bool gui_view = false;                // SUMO is sumo-gui: follow the ego and show cost and lane changes (gui_view.hpp)
  GuiViewConfig gui;                    // the view's settings (used with gui_view)
};

// The environment of docs/design_choices.md, Environment over one SUMO process. Not thread-safe; one client at a time.
// Reset parameters are validated before SUMO sees them (bad_request). After any sumo_error the
// connection is checked on the next reset and, if SUMO is gone, reconnected on the same port (waiting up
// to reconnect_timeout_s for a supervisor to restart SUMO). With gui_view, each reset and step also
// updates sumo-gui's view (GuiView); a SUMO without a GUI turns that off with one warning.
class SumoEnvironment final : public Environment {
 public:
  // Stores the config; does not connect yet.
  explicit SumoEnvironment(SumoEnvConfig config);
  ~SumoEnvironment() override;
  // Connects to SUMO; throws EnvError("sumo_error", ...) naming host and port if it cannot.
  void connect();
  // Closes the TraCI connection (SUMO then ends its run and exits).
  void close();
  // Makes a reset that is waiting for SUMO to come back give up (sumo_error); safe from any thread.
  void request_stop();
  EnvSpec spec() const override;
  StepResult reset(const ResetParams& params) override;
  StepResult step(const Action& action) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lc
