#include "sumo_environment.hpp"

#include <libsumo/libtraci.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "activity.hpp"
#include "actuator.hpp"
#include "episode_rules.hpp"
#include "observation.hpp"
#include "reset_validation.hpp"
#include "reward.hpp"
#include "traci_connection.hpp"
#include "traci_reader.hpp"
#include "ttc.hpp"

namespace lc {
namespace {

constexpr const char* kEgoId = "ego";              // the ego's SUMO id
constexpr const char* kBridgeVersion = "0.1.0";    // reported in the handshake
constexpr int kAgentSpeedMode = 32;                // all speed checks off: the commanded speed is obeyed
constexpr double kLaneChangeDurationS = 1.0;       // how long a commanded lane change request stays active, s
constexpr double kSublaneResolutionM = 0.8;        // --lateral-resolution in sublane mode, m

// Runs one libtraci call; any failure becomes sumo_error and is recorded on the connection: a
// TraCIException is SUMO answering with an error (the connection is probed before the next reset), any
// other exception (tcpip socket errors, FatalTraCIError) a lost connection (reconnected on the next reset).
// While it waits, the heartbeat shows the call with limit_s (< 0: the connection's call limit): past it
// SUMO's supervisor takes SUMO as hung and kills it, which ends the call with a lost connection.
template <class F>
auto traci_call(TraciConnection& conn, const std::string& what, F&& f, double limit_s = -1.0) -> decltype(f()) {
  const auto waiting = BridgeActivity::instance().enter(BridgePhase::kSumoCall, what,
                                                        limit_s < 0 ? conn.call_limit_s() : limit_s);
  try {
    return f();
  } catch (const EnvError&) {
    throw;
  } catch (const libsumo::TraCIException& e) {
    conn.mark_failed(false);
    throw EnvError("sumo_error", what + ": SUMO answered: " + e.what());
  } catch (const std::exception& e) {
    conn.mark_failed(true);
    throw EnvError("sumo_error", what + ": " + e.what() + "; " + conn.lost_hint());
  }
}

// Runs GUI calls (only with gui_view): SUMO answering with an error (plain sumo has no GUI domain, or the
// view is missing) turns the view off with one warning; a lost connection is a sumo_error as for any call.
template <class F>
void gui_call(TraciConnection& conn, std::unique_ptr<GuiView>& gui, const char* what, F&& f) {
  if (!gui) return;
  traci_call(conn, std::string("gui view: ") + what, [&] {
    try {
      f(*gui);
    } catch (const libsumo::TraCIException& e) {
      spdlog::warn("--gui-view is off from now on: {}: SUMO answered: {} (is SUMO sumo-gui?)", what, e.what());
      gui.reset();
    }
  });
}

TraciConnectionConfig connection_config(const SumoEnvConfig& c) {
  TraciConnectionConfig t;
  t.host = c.sumo_host;
  t.port = c.sumo_port;
  t.reconnect_timeout_s = c.reconnect_timeout_s;
  t.sumo_log_path = c.sumo_log_path;
  t.call_limit_s = c.sumo_call_limit_s;
  t.connect_limit_s = c.sumo_connect_limit_s;
  return t;
}

}  // namespace

struct SumoEnvironment::Impl {
  SumoEnvConfig config;              // as given
  std::unique_ptr<TraciConnection> conn;  // the libtraci connection (reconnected after SUMO was lost)
  bool active = false;               // an episode is running (reset done, not ended)
  ResetParams params;                // the running episode's parameters
  double episode_start_s = 0.0;      // sim time of the reset observation, s
  int episode_step = 0;              // steps taken in the episode
  SumoReading last;                  // reading after the latest reset or step
  std::array<double, kStateDim> last_state{};  // state after the latest reset or step
  double prev_accel_mps2 = 0.0;      // a_{t-1}: executed acceleration of the previous step (0 after reset)
  std::unique_ptr<GuiView> gui;      // sumo-gui's view (null without gui_view, or once SUMO refused GUI calls)

  // This process's per-episode route file (pid and port keep several bridges apart in one work_dir).
  std::string route_file() const {
    return (std::filesystem::path(config.work_dir) /
            ("episode_" + std::to_string(::getpid()) + "_" + std::to_string(config.sumo_port) + ".rou.xml"))
        .string();
  }
};

SumoEnvironment::SumoEnvironment(SumoEnvConfig config) : impl_(std::make_unique<Impl>()) {
  impl_->config = std::move(config);
  // SUMO resolves paths against its own working directory: hand it absolute ones.
  auto& c = impl_->config;
  if (c.work_dir.empty()) c.work_dir = (std::filesystem::temp_directory_path() / "lc_bridge").string();
  c.work_dir = std::filesystem::absolute(c.work_dir).string();
  if (!c.sumocfg_path.empty()) c.sumocfg_path = std::filesystem::absolute(c.sumocfg_path).string();
  if (!c.sumo_log_path.empty()) c.sumo_log_path = std::filesystem::absolute(c.sumo_log_path).string();
  impl_->conn = std::make_unique<TraciConnection>(connection_config(c));
  if (c.gui_view) impl_->gui = std::make_unique<GuiView>(c.gui);
}

SumoEnvironment::~SumoEnvironment() {
  try {
    close();
  } catch (...) {
  }
}

void SumoEnvironment::connect() {
  std::signal(SIGPIPE, SIG_IGN);
  impl_->conn->connect(impl_->config.connect_retries);
  spdlog::info("connected to {} at {}", impl_->conn->sumo_version(), impl_->conn->where());
}

void SumoEnvironment::close() {
  impl_->active = false;
  impl_->conn->close();
}

void SumoEnvironment::request_stop() { impl_->conn->request_stop(); }

EnvSpec SumoEnvironment::spec() const {
  EnvSpec s;
  s.sumo_version = impl_->conn->sumo_version();
  s.bridge_version = kBridgeVersion;
  s.sublane = impl_->config.sublane;
  s.road_length_m = impl_->config.layout.road_length_m;
  s.lanes = impl_->config.layout.lanes;
  s.ttc_threshold_s = kTtcThresholdS;
  s.missing_gap_m = impl_->config.missing_gap_m;
  s.speed_limit_mps = kSpeedBandHighMps;
  return s;
}

StepResult SumoEnvironment::reset(const ResetParams& params) {
  Impl& m = *impl_;
  m.active = false;
  // Everything SUMO could not serve is refused before SUMO sees it.
  validate_reset_params(params, m.config.layout);
  const EpisodeLayout layout = make_episode_layout(params, m.config.layout);
  if (m.config.sumocfg_path.empty() || !std::filesystem::is_regular_file(m.config.sumocfg_path))
    throw EnvError("sumo_error", "reset: scenario file '" + m.config.sumocfg_path + "' does not exist");
  // SUMO's driver gets the traffic's models; the agent's ego needs SL2015 once sublanes are on.
  const std::string ego_type = params.ego_driver == EgoDriver::kSumo ? "ego_sumo"
                               : m.config.sublane                     ? "ego_sublane"
                                                                      : "ego";

  std::error_code ec;
  std::filesystem::create_directories(m.config.work_dir, ec);
  if (ec) throw EnvError("sumo_error", "reset: cannot create work_dir " + m.config.work_dir + ": " + ec.message());
  const std::string route_path = m.route_file();
  {
    std::ofstream out(route_path, std::ios::trunc);
    out << route_file_xml(layout, m.config.layout, ego_type);
    if (!out) throw EnvError("sumo_error", "reset: cannot write the episode route file " + route_path);
  }

  // "--start true": a sumo-gui reloaded over TraCI otherwise waits for its play button (sumo ignores it).
  std::vector<std::string> args = {"-c", m.config.sumocfg_path, "-r", route_path, "--seed",
                                   std::to_string(layout.sumo_seed), "--start", "true"};
  if (m.config.sublane) {
    args.push_back("--lateral-resolution");
    args.push_back(std::to_string(kSublaneResolutionM));
  }
  args.insert(args.end(), m.config.extra_sumo_args.begin(), m.config.extra_sumo_args.end());

  // A lost or suspect connection (after any sumo_error) is checked, and reconnected if SUMO is gone.
  m.conn->ensure();
  TraciConnection& conn = *m.conn;
  // The load and the first step after it (where SUMO reads the files) may take longer than other calls.
  traci_call(conn, "reset: loading " + m.config.sumocfg_path + " with " + route_path,
             [&] { libtraci::Simulation::load(args); }, m.config.sumo_load_limit_s);
  // Vehicles departing at 0 enter the network during the first step. SUMO acknowledges a load before
  // reading the files, so a scenario or argument it rejects shows here (it prints why and quits).
  traci_call(conn, "reset: the first step after loading " + m.config.sumocfg_path + " with " + route_path + " failed",
             [] { libtraci::Simulation::step(); }, m.config.sumo_load_limit_s);
  traci_call(conn, "reset: the ego was not inserted; setting it up", [&] {
    if (params.ego_driver == EgoDriver::kAgent) {
      libtraci::Vehicle::setSpeedMode(kEgoId, kAgentSpeedMode);
      // ResetParams::ego_lane_change_mode; the default 0: no lane changes of SUMO's own, TraCI's are executed.
      libtraci::Vehicle::setLaneChangeMode(kEgoId, params.ego_lane_change_mode);
    }
    subscribe_episode(kEgoId, m.config.missing_gap_m, m.config.context_range_m);
  });
  m.last = traci_call(conn, "reset: reading the subscriptions", [] { return read_subscriptions(kEgoId); });
  if (!m.last.ego_present) throw EnvError("sumo_error", "reset: the ego is not in the simulation after insertion");

  m.params = params;
  m.episode_start_s = m.last.sim_time_s;
  m.episode_step = 0;
  m.prev_accel_mps2 = 0.0;
  StepResult r = observe(m.last, m.config.layout.lanes, m.config.missing_gap_m);
  r.accel_executed_mps2 = 0.0;
  r.state[kAEgo] = 0.0;
  r.lane_change_allowed = is_decision_step(0);
  m.last_state = r.state;
  gui_call(conn, m.gui, "following the ego", [](GuiView& g) { g.on_reset(kEgoId); });
  m.active = true;
  return r;
}

StepResult SumoEnvironment::step(const Action& action) {
  Impl& m = *impl_;
  if (!m.active) throw EnvError("not_reset", "step: no episode is running (reset first; the last one may have ended)");
  if (!std::isfinite(action.accel_mps2))
    throw EnvError("non_finite_action", "step: accel is not a finite number");
  if (action.lane_change != kKeepLane && action.lane_change != kChangeLane)
    throw EnvError("bad_request", "step: lane_change must be 0 or 1, got " + std::to_string(action.lane_change));

  const bool agent = m.params.ego_driver == EgoDriver::kAgent;
  const bool decision = is_decision_step(m.episode_step);
  const int lane_change = agent && decision ? action.lane_change : kKeepLane;
  const int lane_before = m.last.ego.lane;
  const std::array<double, kStateDim> state_before = m.last_state;

  m.active = false;  // stays false if SUMO fails below
  if (agent) {
    // The clipped command through the actuator's lag (ResetParams::accel_lag_alpha; 1: none) from a_{t-1},
    // the acceleration SUMO executed on the previous step (0 after a reset).
    const double accel = lagged_accel(m.prev_accel_mps2, clip_accel(action.accel_mps2), m.params.accel_lag_alpha);
    traci_call(*m.conn, "step: commanding the ego's speed", [&] {
      libtraci::Vehicle::setSpeed(kEgoId, commanded_speed(m.last.ego.speed_mps, accel));
      if (lane_change == kChangeLane) {
        libtraci::Vehicle::changeLane(kEgoId, target_lane(lane_before, m.config.layout.lanes), kLaneChangeDurationS);
      }
    });
  }
  traci_call(*m.conn, "step: simulation step", [] { libtraci::Simulation::step(); });
  m.last = traci_call(*m.conn, "step: reading the subscriptions", [] { return read_subscriptions(kEgoId); });
  if (!m.last.ego_present)
    throw EnvError("sumo_error", "step: the ego left the simulation at t=" + std::to_string(m.last.sim_time_s) + " s");
  ++m.episode_step;

  StepResult r = observe(m.last, m.config.layout.lanes, m.config.missing_gap_m);
  r.lane_change_commanded = lane_change;
  r.accel_commanded_mps2 = action.accel_mps2;
  r.lane_change_executed = m.last.ego.lane != lane_before;
  r.collided = std::find(m.last.colliding_ids.begin(), m.last.colliding_ids.end(), kEgoId) != m.last.colliding_ids.end();

  RewardInputs in;
  in.lane_change_decided = agent ? lane_change == kChangeLane : r.lane_change_executed;
  in.lane_change_front_gap_m = state_before[kDF0];
  in.d_front_m = r.state[kDF0];
  in.d_rear_m = r.state[kDR0];
  in.v_ego_mps = r.ego_speed_mps;
  in.accel_mps2 = r.accel_executed_mps2;
  in.prev_accel_mps2 = m.prev_accel_mps2;
  in.collided = r.collided;
  in.jerk_weight = m.params.jerk_weight;
  r.terms = reward_terms(in);
  r.reward = r.terms.total();

  r.terminated = r.collided;
  r.truncated = !r.terminated &&
                (reached_road_end(r.ego_pos_m, m.config.layout.road_length_m, m.config.road_end_margin_m) ||
                 reached_time_limit(r.sim_time_s - m.episode_start_s, m.params.time_limit_s));
  r.episode_step = m.episode_step;
  r.lane_change_allowed = is_decision_step(m.episode_step);

  m.prev_accel_mps2 = r.accel_executed_mps2;
  m.last_state = r.state;
  gui_call(*m.conn, m.gui, "showing cost and lane changes",
           [&](GuiView& g) { g.on_step(kEgoId, r.cost > 0.0, r.lane_change_executed); });
  m.active = !r.terminated && !r.truncated;
  return r;
}

}  // namespace lc
