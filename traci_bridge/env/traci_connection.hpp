// TraciConnection: the bridge's one libtraci connection to a standalone SUMO, and getting it back
// after SUMO died, quit on a bad load or was restarted on the same port.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

namespace lc {

// Where SUMO is and how long to wait for it to come back.
struct TraciConnectionConfig {
  std::string host = "127.0.0.1";    // SUMO's TraCI host
  int port = 8813;                   // SUMO's --remote-port
  double reconnect_timeout_s = 60.0; // how long a reconnect keeps trying before giving up, s
  double retry_interval_s = 0.25;    // pause between two connection attempts of a reconnect, s
  std::string sumo_log_path;         // SUMO's own log file, read for its "Error:" lines ("" = unknown)
  double call_limit_s = 5.0;         // a TraCI call unanswered this long makes SUMO count as hung, s (0: never)
  double connect_limit_s = 20.0;     // connection attempts failing this long make a running SUMO count as hung, s
};

// One libtraci connection (label "default"). After a failure it is either suspect (SUMO answered with
// an error: probed before reuse) or lost (transport failure: closed and reconnected). Not thread-safe,
// except request_stop().
class TraciConnection {
 public:
  // Stores the config; does not connect.
  explicit TraciConnection(TraciConnectionConfig config);
  // Connects now, with `retries` further attempts 1 s apart; throws EnvError("sumo_error") naming host:port.
  void connect(int retries);
  // Makes sure a working connection exists before a reset: reuses a healthy one, probes a suspect one,
  // else closes it and reconnects for up to reconnect_timeout_s. Throws EnvError("sumo_error").
  void ensure();
  // Records a failed libtraci call: transport = the socket failed (SUMO is gone), else SUMO answered an error.
  void mark_failed(bool transport);
  // Closes the connection if one is open (a standalone SUMO then exits). Never throws.
  void close();
  // Makes a reconnect in progress (on another thread) give up at its next attempt; thread-safe.
  void request_stop();
  // True while a connection is open and not known to be lost.
  bool usable() const { return open_ && !lost_; }
  // SUMO's version string as reported on the latest connect.
  const std::string& sumo_version() const { return sumo_version_; }
  // How long a TraCI call may wait for SUMO before SUMO counts as hung, s (0: no limit).
  double call_limit_s() const { return config_.call_limit_s; }
  // "host:port" for messages.
  std::string where() const;
  // The last (up to 3) "Error:" lines SUMO wrote to its log since the latest connect, joined by " / ",
  // or "" if there are none or the log is unknown.
  std::string sumo_complaint() const;
  // A sentence for sumo_error messages after a lost connection: what SUMO said, where its log is, and
  // that the next reset reconnects.
  std::string lost_hint() const;
  // Where SUMO's own output is, for messages ("its log FILE" or "its console output").
  std::string log_hint() const;

 private:
  // One attempt (no libtraci retries); true on success, else last_error_ says why.
  bool attempt();
  // Drops the libtraci connection whatever its state (close if libtraci holds one).
  void drop();

  TraciConnectionConfig config_;          // as given
  bool open_ = false;                     // libtraci holds a connection we opened
  bool lost_ = false;                     // a transport failure: the connection is dead
  bool suspect_ = false;                  // SUMO answered an error: probe before the next reset
  std::string sumo_version_;              // from the latest connect
  std::string last_error_;                // why the latest attempt failed
  std::uintmax_t log_offset_ = 0;         // size of SUMO's log at the latest connect, bytes
  std::atomic<bool> stop_requested_{false};  // set by request_stop()
};

}  // namespace lc
