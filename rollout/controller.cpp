#include "controller.hpp"

#include <stdexcept>

namespace lc {

Action RandomController::act(const StepResult& observation) {
  std::uniform_real_distribution<double> accel(kAccelMinMps2, kAccelMaxMps2);
  std::bernoulli_distribution change(lane_change_prob_);
  Action action;
  action.accel_mps2 = accel(rng_);
  // Draw on every step so the acceleration sequence does not depend on the decision steps.
  const bool wants_change = change(rng_);
  action.lane_change = observation.lane_change_allowed && wants_change ? kChangeLane : kKeepLane;
  return action;
}

std::unique_ptr<Controller> make_controller(const std::string& name, double constant_accel_mps2,
                                            double lane_change_prob) {
  if (name == "random") return std::make_unique<RandomController>(lane_change_prob);
  if (name == "constant") return std::make_unique<ConstantController>(constant_accel_mps2);
  if (name == "sumo") return std::make_unique<SumoDriverController>();
  throw std::invalid_argument("unknown controller \"" + name + "\" (expected random, constant or sumo)");
}

}  // namespace lc
