// EnvClient: a blocking client of traci_bridge (PROTOCOL.md). One request in flight at a time.
#pragma once

#include <memory>
#include <string>

#include "env_types.hpp"

namespace lc {

// Talks to one bridge. Every call throws lc::EnvError: with the bridge's error code on an error reply
// (e.g. "not_reset", "sumo_error", "busy"), "connection" when the bridge cannot be reached or the
// connection dies (the client is then disconnected), "bad_reply" when a reply is malformed.
class EnvClient {
 public:
  EnvClient();
  ~EnvClient();
  EnvClient(const EnvClient&) = delete;
  EnvClient& operator=(const EnvClient&) = delete;

  // Opens a TCP connection to the bridge at host:port (no request sent yet).
  void connect(const std::string& host, int port);
  // Handshake; must be the first request. Returns the bridge's env spec (with the protocol constants).
  EnvSpec hello(const std::string& client_name);
  // The env spec again (after hello).
  EnvSpec spec();
  // Starts an episode; returns its first observation. Waits up to the reset timeout (set_reset_timeout_s).
  StepResult reset(const ResetParams& params);
  // The same, waiting up to timeout_s for the reply (0: forever) whatever the client's timeouts.
  StepResult reset(const ResetParams& params, double timeout_s);
  // One 0.1 s step with the given action. Waits up to the reply timeout (set_reply_timeout_s).
  StepResult step(const Action& action);
  // The same, waiting up to timeout_s for the reply (0: forever) whatever the client's timeouts.
  StepResult step(const Action& action, double timeout_s);
  // Sends close (if connected), then closes the socket. Never throws.
  void close();
  // Closes the socket without a request (after a failure: a hung or dead bridge is not asked). Never throws.
  void disconnect();
  // Longest wait for the reply to any request but reset, s (0: forever, the default), and to a reset too
  // until set_reset_timeout_s is called; past it the call throws "connection" naming the request, the time
  // and `source` (the setting it came from, e.g. "connection.step_timeout_s"), and disconnects.
  void set_reply_timeout_s(double timeout_s, const std::string& source = "reply_timeout_s");
  // Longest wait for the reply to a reset, s (0: forever): a reset may wait for SUMO to be restarted.
  void set_reset_timeout_s(double timeout_s, const std::string& source = "reset_timeout_s");
  // True while the socket is open.
  bool connected() const;
  // "host:port" of the bridge, for messages.
  const std::string& address() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lc
