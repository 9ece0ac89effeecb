// RequestHandler: the protocol state machine of one client connection (PROTOCOL.md), without I/O.
// Turns one request payload into one reply payload, calling the Environment as needed.
#pragma once

#include <string>
#include <string_view>

#include "environment.hpp"

namespace lc {

// One reply to send back.
struct Reply {
  std::string payload;            // JSON text of the reply
  bool close_connection = false;  // close the connection after sending (close, version_mismatch)
  bool is_error = false;          // an error reply
};

// Per-connection state: handshake done, episode running. Not thread-safe.
class RequestHandler {
 public:
  // Serves env; env must outlive the handler.
  explicit RequestHandler(Environment& env);
  // Handles one request payload (the bytes of one frame) and returns its reply. Never throws.
  Reply handle(std::string_view payload);
  // Name the client gave in hello ("" before).
  const std::string& client_name() const { return client_name_; }
  // Number of step requests served successfully.
  long steps_served() const { return steps_served_; }

 private:
  Reply dispatch(std::string_view payload);

  Environment& env_;           // the served environment
  bool greeted_ = false;       // hello succeeded
  bool episode_running_ = false;  // a reset succeeded and the episode has not ended
  bool was_reset_ = false;        // a reset was requested on this connection
  bool ego_driven_by_sumo_ = false;  // the running episode's ego_driver is "sumo"
  std::string client_name_;    // from hello
  long steps_served_ = 0;      // successful steps
};

}  // namespace lc
