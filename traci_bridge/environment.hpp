// The interface between the bridge's socket server and the environment it serves.
// SumoEnvironment (traci_bridge/env) implements it over libtraci; tests may implement it with a fake.
#pragma once

#include "env_types.hpp"

namespace lc {

// A resettable lane-change environment. Methods throw lc::EnvError with a PROTOCOL.md code on failure.
class Environment {
 public:
  virtual ~Environment() = default;
  // Properties sent to clients in the handshake.
  virtual EnvSpec spec() const = 0;
  // Starts a new episode; returns the first observation (zero reward and cost).
  virtual StepResult reset(const ResetParams& params) = 0;
  // Applies one action for one 0.1 s step (action must be finite; the server checks that first).
  virtual StepResult step(const Action& action) = 0;
};

}  // namespace lc
