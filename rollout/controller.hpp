// Scripted controllers of the rollout tool: which action to send, given the last observation.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <string>

#include "env_types.hpp"

namespace lc {

// Chooses the action for the next step.
class Controller {
 public:
  virtual ~Controller() = default;
  // Called once per episode before its first step, with the episode seed.
  virtual void start_episode(std::uint64_t seed) = 0;
  // The action for the step after observation.
  virtual Action act(const StepResult& observation) = 0;
  // Who drives the ego (sumo: the bridge ignores the actions).
  virtual EgoDriver ego_driver() const { return EgoDriver::kAgent; }
};

// Uniform acceleration in [kAccelMinMps2, kAccelMaxMps2]; on decision steps a lane change with
// probability lane_change_prob. Reproducible: the episode seed seeds the generator.
class RandomController final : public Controller {
 public:
  explicit RandomController(double lane_change_prob) : lane_change_prob_(lane_change_prob) {}
  void start_episode(std::uint64_t seed) override { rng_.seed(seed ^ 0x9e3779b97f4a7c15ull); }
  Action act(const StepResult& observation) override;

 private:
  double lane_change_prob_;  // probability of deciding a lane change on a decision step
  std::mt19937_64 rng_;      // per-episode generator
};

// Always the same acceleration, never a lane change.
class ConstantController final : public Controller {
 public:
  explicit ConstantController(double accel_mps2) : accel_mps2_(accel_mps2) {}
  void start_episode(std::uint64_t) override {}
  Action act(const StepResult&) override { return Action{accel_mps2_, kKeepLane}; }

 private:
  double accel_mps2_;  // commanded acceleration, m/s^2
};

// SUMO's own driver drives the ego; the actions sent are placeholders (0, keep).
class SumoDriverController final : public Controller {
 public:
  void start_episode(std::uint64_t) override {}
  Action act(const StepResult&) override { return Action{0.0, kKeepLane}; }
  EgoDriver ego_driver() const override { return EgoDriver::kSumo; }
};

// Makes the controller named "random", "constant" or "sumo"; throws std::invalid_argument otherwise.
std::unique_ptr<Controller> make_controller(const std::string& name, double constant_accel_mps2,
                                            double lane_change_prob);

}  // namespace lc
