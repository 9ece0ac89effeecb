// BridgeLink: one bridge as `agent train` and `agent eval` use it. After a failure (the bridge or its SUMO
// died, a reply timed out) the link is down: it reconnects in the background with exponential backoff
// (handshake, then the episode's reset), and it measures how long it has been down so that the caller
// can give up past connection.unreachable_limit_s. A step (and the handshake) waits connection.step_timeout_s
// for its reply, a reset connection.reset_timeout_s, both within connection.reply_timeout_s.
#pragma once

#include <chrono>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "env_client.hpp"
#include "run_files.hpp"
#include "train_config.hpp"

namespace lc::app {

// True for the errors a restarted bridge or SUMO cures (connection, timeout, sumo_error, bad_reply, busy);
// false for the ones that would fail again (bad_request, not_reset, version_mismatch, ...).
bool is_bridge_failure(const EnvError& e);

// Thrown when a bridge stays down past connection.unreachable_limit_s; the message names it.
struct BridgeUnreachable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class BridgeLink {
 public:
  BridgeLink(BridgeAddress where, std::string client_name, ConnectionSettings settings);
  ~BridgeLink();
  BridgeLink(BridgeLink&&) noexcept;
  BridgeLink& operator=(BridgeLink&&) noexcept;

  // Connects and handshakes now (no retry: a bridge missing at the start is a setup error). Throws EnvError.
  EnvSpec connect_now();
  // The connection (valid while up()).
  EnvClient& client() { return *client_; }
  // True while the connection is usable.
  bool up() const { return up_; }
  // Marks the link down after a failure: drops the connection, starts the down clock, schedules a reconnect.
  void fail(const std::string& what);
  // While down: starts a reconnect + reset(params) attempt when one is due, or collects a finished one. Returns
  // the episode's first observation once up again. Throws BridgeUnreachable past the limit, or the attempt's
  // EnvError when it is not a bridge failure (e.g. bad_request).
  std::optional<StepResult> poll_revive(const ResetParams& params);
  // Blocking reconnect + reset(params) until up; stop() returning true gives up (returns nullopt). Throws as
  // poll_revive does.
  std::optional<StepResult> revive_blocking(const ResetParams& params, const std::function<bool()>& stop);
  // Seconds since the link went down (0 while up).
  double down_s() const;
  // "host:port".
  const std::string& address() const { return address_; }
  // Reconnections that succeeded so far.
  int reconnections() const { return reconnections_; }
  // How long the latest outage lasted, s (set when the link comes back up).
  double last_outage_s() const { return last_outage_s_; }
  // Why the link went down (latest failure).
  const std::string& last_error() const { return last_error_; }

 private:
  struct Attempt;  // result of one background reconnect
  using Clock = std::chrono::steady_clock;

  BridgeAddress where_;
  std::string address_;
  std::string client_name_;
  ConnectionSettings settings_;
  std::unique_ptr<EnvClient> client_;
  bool up_ = false;
  Clock::time_point down_since_{};   // when the link went down
  Clock::time_point next_attempt_{}; // when the next reconnect may start
  double retry_wait_s_ = 0.0;        // wait after the next failed attempt, s
  std::string last_error_;           // why the link is down (latest failure)
  int reconnections_ = 0;
  double last_outage_s_ = 0.0;       // duration of the latest outage, s
  std::future<std::shared_ptr<Attempt>> attempt_;  // reconnect in progress
};

}  // namespace lc::app
