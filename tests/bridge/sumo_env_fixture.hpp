// Test fixture: a real sumo on a free port and a SumoEnvironment connected to it.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "child_process.hpp"
#include "sumo_environment.hpp"

namespace lc::test {

// Path of the scenario's sumocfg.
std::string scenario_sumocfg();

// Starts sumo and connects a SumoEnvironment; tears both down after the test.
class SumoEnvTest : public ::testing::Test {
 protected:
  // Starts sumo and connects; sublane and extra load arguments as given.
  void start(bool sublane = false, const std::vector<std::string>& extra_sumo_args = {});
  void TearDown() override;
  // Reset parameters: seed, density (veh/km per lane), driver.
  static ResetParams params(std::uint64_t seed, double density, EgoDriver driver = EgoDriver::kAgent);

  std::string work_dir;                      // per-test directory for route files and outputs
  std::unique_ptr<SumoProcess> sumo;         // the sumo child
  std::unique_ptr<SumoEnvironment> env;      // the environment under test
};

}  // namespace lc::test
