// HeartbeatWriter: a thread that rewrites a file every interval with what the bridge's main thread is doing
// (BridgeActivity), so that supervisors can tell a bridge that stopped answering from a busy one, and a
// SUMO that stopped answering from a slow one (launch_scripts/supervise.sh --heartbeat-file and
// --client-heartbeat-file). The file holds one line:
//   pid=4711 seq=812 phase=sumo_call phase_ms=5230 limit_ms=5000 what=step: simulation step
// pid: the bridge's; seq: counts the writes (a supervisor sees the bridge alive while it changes);
// phase: idle, request, sumo_call or waiting_for_sumo; phase_ms: how long the phase has lasted, ms;
// limit_ms: how long it may last before SUMO counts as hung, ms (0: no limit); what: the request or call.
// It is written to FILE.tmp and renamed, so a reader never sees half a line. A main thread that stays in
// its own code (phase request, no TraCI call) for stuck_limit_s gets no more heartbeats: the bridge then
// counts as hung too.
#pragma once

#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>

#include "activity.hpp"

namespace lc {

// Where and how often to write the heartbeat.
struct HeartbeatOptions {
  std::string path;              // the heartbeat file ("": none)
  double interval_s = 0.5;       // between two writes, s
  double stuck_limit_s = 30.0;   // the main thread in its own code this long without a phase change: no
                                 // more heartbeats, s
};

class HeartbeatWriter {
 public:
  // Starts the thread (writes the first heartbeat at once); nothing when options.path is empty.
  HeartbeatWriter(HeartbeatOptions options, const BridgeActivity& activity);
  // Stops the thread and removes the file.
  ~HeartbeatWriter();
  HeartbeatWriter(const HeartbeatWriter&) = delete;
  HeartbeatWriter& operator=(const HeartbeatWriter&) = delete;
  // The line the next write would hold (without its newline), for tests and logs.
  std::string line(unsigned long long seq) const;

 private:
  void run();
  // Writes one heartbeat; false (and one warning) when the file cannot be written.
  bool write(unsigned long long seq);

  HeartbeatOptions options_;           // as given
  const BridgeActivity& activity_;     // what is published
  std::mutex mutex_;                   // guards stop_
  std::condition_variable wake_;       // ends a pause early on stop
  bool stop_ = false;                  // the destructor asked the thread to end
  std::thread thread_;                 // the writer
};

}  // namespace lc
