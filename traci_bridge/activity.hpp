// BridgeActivity: what the bridge's main thread is doing (waiting for a client, serving a request, waiting
// for SUMO's reply to a TraCI call, waiting for SUMO to accept a connection), since when, and how long that
// may take before SUMO counts as hung. The bridge's heartbeat thread (server/heartbeat.hpp) publishes it;
// the supervisors (launch_scripts/supervise.sh) read it. Thread-safe.
#pragma once

#include <chrono>
#include <mutex>
#include <string>
#include <utility>

namespace lc {

// The main thread's phase.
enum class BridgePhase {
  kIdle,            // waiting for a client or for its next request
  kRequest,         // serving a request in the bridge's own code
  kSumoCall,        // waiting for SUMO to answer a TraCI call (libtraci blocks without a timeout)
  kWaitingForSumo,  // (re)connecting to SUMO: waiting for it to accept the TraCI connection
};

// The phase's name in the heartbeat file: "idle", "request", "sumo_call", "waiting_for_sumo".
inline const char* bridge_phase_name(BridgePhase phase) {
  switch (phase) {
    case BridgePhase::kIdle:
      return "idle";
    case BridgePhase::kRequest:
      return "request";
    case BridgePhase::kSumoCall:
      return "sumo_call";
    case BridgePhase::kWaitingForSumo:
      return "waiting_for_sumo";
  }
  return "idle";
}

// One reading of BridgeActivity.
struct ActivitySnapshot {
  BridgePhase phase = BridgePhase::kIdle;  // what the main thread does
  double phase_s = 0.0;    // how long it has been in this phase, s
  double quiet_s = 0.0;    // since the main thread last entered or left any phase, s
  double limit_s = 0.0;    // how long the phase may last before SUMO counts as hung, s (0: no limit)
  std::string what;        // the request or TraCI call ("step: simulation step")
};

class BridgeActivity {
  using Clock = std::chrono::steady_clock;
  // One phase: what, since when, with what limit.
  struct State {
    BridgePhase phase = BridgePhase::kIdle;  // the phase
    Clock::time_point since = Clock::now();  // when it began
    double limit_s = 0.0;                    // its limit, s (0: none)
    std::string what;                        // the request or call
  };

 public:
  // Restores the enclosing phase (with its own start time) when it goes out of scope.
  class Scope {
   public:
    // Made by BridgeActivity::enter: previous is the phase to restore.
    Scope(BridgeActivity& owner, State previous) : owner_(&owner), previous_(std::move(previous)) {}
    // Takes over other's restore (other then restores nothing).
    Scope(Scope&& other) noexcept : owner_(std::exchange(other.owner_, nullptr)), previous_(std::move(other.previous_)) {}
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;
    Scope& operator=(Scope&&) = delete;
    // Restores the enclosing phase.
    ~Scope() {
      if (owner_) owner_->restore(std::move(previous_));
    }

   private:
    BridgeActivity* owner_;  // null once moved from
    State previous_;         // the phase to go back to
  };

  // The process's one instance (libtraci's connection is process-wide as well).
  static BridgeActivity& instance() {
    static BridgeActivity activity;
    return activity;
  }

  // Enters phase (doing what, allowed limit_s seconds, 0: unlimited) until the returned scope ends.
  [[nodiscard]] Scope enter(BridgePhase phase, std::string what, double limit_s = 0.0) {
    std::lock_guard<std::mutex> lock(mutex_);
    State previous = state_;
    state_.phase = phase;
    state_.since = Clock::now();
    state_.limit_s = limit_s;
    state_.what = std::move(what);
    changed_ = state_.since;
    return Scope(*this, std::move(previous));
  }

  // The current phase, how long it has lasted and its limit.
  ActivitySnapshot snapshot() const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto now = Clock::now();
    ActivitySnapshot s;
    s.phase = state_.phase;
    s.phase_s = std::chrono::duration<double>(now - state_.since).count();
    s.quiet_s = std::chrono::duration<double>(now - changed_).count();
    s.limit_s = state_.limit_s;
    s.what = state_.what;
    return s;
  }

 private:
  void restore(State previous) {
    std::lock_guard<std::mutex> lock(mutex_);
    state_ = std::move(previous);
    changed_ = Clock::now();
  }

  mutable std::mutex mutex_;              // guards state_ and changed_
  State state_;                           // the current phase
  Clock::time_point changed_ = Clock::now();  // latest enter or restore
};

}  // namespace lc
