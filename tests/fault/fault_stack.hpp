// Test fixture for fault tests: a real sumo on a fixed TraCI port that the test can kill and start again
// on the same port, and the real traci_bridge executable connected to it (short reconnect timeout).
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "child_process.hpp"
#include "env_types.hpp"

namespace lc {
class EnvClient;
}

namespace lc::test {

// Whole text of a file ("" if it cannot be read).
std::string read_text(const std::filesystem::path& path);

// What run_episode did.
struct EpisodeRun {
  int steps = 0;       // steps taken after the reset
  bool ended = false;  // the last step was terminated or truncated
};

// Resets client with params and drives the ego (speed keeping, no lane changes) until the episode ends
// or max_steps steps were taken.
EpisodeRun run_episode(EnvClient& client, const ResetParams& params, int max_steps = 400);

// A per-test directory under the temp dir, named after the test; removed after a passing test.
class TestDir {
 public:
  // Creates the directory for the running test.
  TestDir();
  // Removes it unless the test failed (its logs are then kept for reading).
  ~TestDir();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;  // the directory
};

// A sumo the test can kill and restart on the same port, and a traci_bridge connected to it.
class FaultStack : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;

  // Starts sumo on sumo_port_ (log dir/sumo.log); waits for it to listen when wait is true.
  void start_sumo(bool wait = true);
  // SIGKILLs sumo and reaps it.
  void kill_sumo();
  // Arguments the bridge is started with (after the fixture's own): override to add some.
  virtual std::vector<std::string> extra_bridge_args() const { return {}; }
  // The scenario sumo and the bridge load (default: the project's).
  virtual std::string sumocfg() const;
  std::unique_ptr<TestDir> dir_;           // logs, route files
  int sumo_port_ = 0;                      // sumo's TraCI port (the same across restarts)
  int bridge_port_ = 0;                    // the bridge's client port
  std::unique_ptr<ChildProcess> sumo_;     // the current sumo
  std::unique_ptr<ChildProcess> bridge_;   // the bridge
  double reconnect_timeout_s_ = 20.0;      // the bridge's --sumo-reconnect-timeout-s, s
};

}  // namespace lc::test
