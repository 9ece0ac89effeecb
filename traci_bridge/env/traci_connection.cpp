#include "traci_connection.hpp"

#include <libsumo/libtraci.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "activity.hpp"
#include "env_types.hpp"

// libtraci keeps its connections in a static map under a label ("default" here); Simulation::close()
// dereferences the active connection without a check, so it is only called while isLoaded() says one
// exists. A close() on a dead socket throws before libtraci forgets the connection; the next init()
// then replaces it (a failed init() deletes it), so a second init works after the first connection died.

namespace lc {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::size_t kMaxErrorLines = 3;           // SUMO "Error:" lines quoted in a message
constexpr std::uintmax_t kLogTailBytes = 64 * 1024;  // how much of SUMO's log is searched for its error, bytes

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", s);
  return buf;
}

std::uintmax_t file_size_or_zero(const std::string& path) {
  if (path.empty()) return 0;
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  return ec ? 0 : size;
}

}  // namespace

TraciConnection::TraciConnection(TraciConnectionConfig config) : config_(std::move(config)) {}

std::string TraciConnection::where() const { return config_.host + ":" + std::to_string(config_.port); }

void TraciConnection::drop() {
  if (libtraci::Simulation::isLoaded()) {
    try {
      const auto waiting =
          BridgeActivity::instance().enter(BridgePhase::kSumoCall, "closing the TraCI connection", config_.call_limit_s);
      libtraci::Simulation::close();
    } catch (const std::exception& e) {
      spdlog::debug("closing the old TraCI connection to {}: {}", where(), e.what());
    }
  }
  open_ = false;
  lost_ = false;
  suspect_ = false;
}

bool TraciConnection::attempt() {
  drop();
  try {
    const auto waiting = BridgeActivity::instance().enter(
        BridgePhase::kSumoCall, "connecting: TraCI version query to SUMO at " + where(), config_.call_limit_s);
    sumo_version_ = libtraci::Simulation::init(config_.port, 0, config_.host).second;
    open_ = true;
    log_offset_ = file_size_or_zero(config_.sumo_log_path);
    return true;
  } catch (const std::exception& e) {
    last_error_ = e.what();
    // init() may have opened the socket before SUMO failed the version query: forget it next time.
    open_ = libtraci::Simulation::isLoaded();
    lost_ = open_;
    return false;
  }
}

void TraciConnection::connect(int retries) {
  const int attempts = std::max(1, retries + 1);
  const auto waiting = BridgeActivity::instance().enter(BridgePhase::kWaitingForSumo,
                                                        "connecting to SUMO at " + where(), config_.connect_limit_s);
  for (int i = 1; i <= attempts; ++i) {
    if (attempt()) return;
    if (i < attempts && !stop_requested_) std::this_thread::sleep_for(std::chrono::seconds(1));
    if (stop_requested_) break;
  }
  throw EnvError("sumo_error", "cannot connect to SUMO at " + where() + " (" + std::to_string(attempts) +
                                   " attempts): " + last_error_);
}

void TraciConnection::ensure() {
  if (open_ && !lost_ && !suspect_) return;
  if (open_ && !lost_) {
    try {
      const auto waiting = BridgeActivity::instance().enter(
          BridgePhase::kSumoCall, "reset: checking SUMO after its error (version query)", config_.call_limit_s);
      libtraci::Simulation::getVersion();
      suspect_ = false;
      return;
    } catch (const std::exception& e) {
      spdlog::warn("SUMO at {} does not answer after its last error ({})", where(), e.what());
    }
  }
  const bool had_connection = open_ || !sumo_version_.empty();
  spdlog::warn("{} SUMO at {}: waiting up to {} s for it on port {}", had_connection ? "reconnecting to" : "connecting to",
               where(), seconds_text(config_.reconnect_timeout_s), config_.port);
  const auto waiting = BridgeActivity::instance().enter(
      BridgePhase::kWaitingForSumo, "reset: reconnecting to SUMO at " + where(), config_.connect_limit_s);
  const auto start = Clock::now();
  const auto deadline = start + std::chrono::duration_cast<Clock::duration>(
                                    std::chrono::duration<double>(std::max(0.0, config_.reconnect_timeout_s)));
  int attempts = 0;
  for (;;) {
    if (stop_requested_)
      throw EnvError("sumo_error", "reset: the bridge is stopping; SUMO at " + where() + " was not reconnected");
    ++attempts;
    if (attempt()) {
      const double waited_s = std::chrono::duration<double>(Clock::now() - start).count();
      spdlog::info("connected to {} at {} after {} s ({} attempts)", sumo_version_, where(), seconds_text(waited_s),
                   attempts);
      return;
    }
    const auto now = Clock::now();
    if (now >= deadline) break;
    const auto pause = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(config_.retry_interval_s));
    std::this_thread::sleep_for(std::min(pause, deadline - now));
  }
  throw EnvError("sumo_error", "reset: SUMO at " + where() + " is not back after " +
                                   seconds_text(config_.reconnect_timeout_s) + " s (" + std::to_string(attempts) +
                                   " attempts; last error: " + last_error_ + "); start it again on the same port (sumo "
                                   "--remote-port " + std::to_string(config_.port) +
                                   ", or launch_scripts/start_sumo.sh --port " + std::to_string(config_.port) +
                                   "); " + log_hint());
}

void TraciConnection::mark_failed(bool transport) {
  if (transport)
    lost_ = true;
  else
    suspect_ = true;
}

void TraciConnection::close() {
  if (open_) drop();  // only a connection this object opened (libtraci's state is process-wide)
}

void TraciConnection::request_stop() { stop_requested_ = true; }

std::string TraciConnection::sumo_complaint() const {
  if (config_.sumo_log_path.empty()) return "";
  std::ifstream in(config_.sumo_log_path, std::ios::binary);
  if (!in) return "";
  const std::uintmax_t size = file_size_or_zero(config_.sumo_log_path);
  std::uintmax_t from = size < log_offset_ ? 0 : log_offset_;  // a log rewritten since: read it all
  if (size - from > kLogTailBytes) from = size - kLogTailBytes;
  in.seekg(static_cast<std::streamoff>(from));
  std::vector<std::string> errors;
  std::string line;
  bool in_error = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.rfind("Error:", 0) == 0) {
      errors.push_back(line);
      in_error = true;
    } else if (in_error && !line.empty() && line.front() == ' ') {
      errors.back() += line;  // SUMO indents the continuation of a long message
    } else {
      in_error = false;
    }
  }
  // SUMO often prints the cause first and its consequence after: keep the last few, in order.
  const std::size_t first = errors.size() > kMaxErrorLines ? errors.size() - kMaxErrorLines : 0;
  std::string complaint;
  for (std::size_t i = first; i < errors.size(); ++i) complaint += (complaint.empty() ? "" : " / ") + errors[i];
  return complaint;
}

std::string TraciConnection::log_hint() const {
  return config_.sumo_log_path.empty() ? "SUMO's own console output says why"
                                       : "SUMO's log: " + config_.sumo_log_path;
}

std::string TraciConnection::lost_hint() const {
  std::string hint = "the connection to SUMO at " + where() + " is lost (SUMO quit or was killed)";
  if (const std::string said = sumo_complaint(); !said.empty()) hint += "; SUMO said \"" + said + "\"";
  hint += "; " + log_hint() + "; the next reset reconnects (waiting up to " +
          seconds_text(config_.reconnect_timeout_s) + " s for SUMO on port " + std::to_string(config_.port) + ")";
  return hint;
}

}  // namespace lc
