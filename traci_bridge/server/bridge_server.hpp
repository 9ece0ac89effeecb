// BridgeServer: serves one lane-change Environment to clients over TCP (PROTOCOL.md), with Boost.Asio.
// One client at a time; a client connecting meanwhile waits busy_grace_s for the served one to leave
// (so a client that reconnects at once is served), then gets a `busy` error reply and is disconnected.
#pragma once

#include <utility>  // before Asio: Boost 1.74 with C++20 needs std::exchange declared

#include <boost/asio.hpp>
#include <memory>
#include <string>

#include "environment.hpp"

namespace lc {

// Where and how to serve.
struct BridgeServerOptions {
  std::string bind_address = "127.0.0.1";  // interface to listen on
  int port = 9100;                         // TCP port (0: any free port, see BridgeServer::port)
  double idle_timeout_s = 0.0;             // drop a client silent for this long, s (0: never)
  double busy_grace_s = 0.25;              // a client arriving while another is served waits this long
                                           // for it to leave before getting busy, s
};

// Counters of what the server did (for logs and tests).
struct BridgeServerStats {
  long clients_served = 0;    // connections that were served (not rejected as busy)
  long clients_rejected = 0;  // connections rejected with busy
  long requests = 0;          // requests answered (ok or error)
  long error_replies = 0;     // error replies sent
};

// Serves env on a TCP port. Single-threaded: all work runs in run(); env is called on that thread.
class BridgeServer {
 public:
  // Binds and listens (throws std::runtime_error naming the address if it cannot); env must outlive it.
  BridgeServer(Environment& env, BridgeServerOptions options);
  ~BridgeServer();
  BridgeServer(const BridgeServer&) = delete;
  BridgeServer& operator=(const BridgeServer&) = delete;
  // The port actually listened on.
  int port() const;
  // Serves until stop(); returns after the current request, if any, has been answered.
  void run();
  // Makes run() return; safe to call from any thread or a signal_set handler.
  void stop();
  // The event loop, e.g. to attach a boost::asio::signal_set.
  boost::asio::io_context& io();
  // Counters so far (read from run()'s thread or after it returned).
  BridgeServerStats stats() const;

  struct Impl;  // the server's state, shared with its connections (defined in bridge_server.cpp)

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace lc
