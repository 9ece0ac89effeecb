#include "fault_stack.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "env_client.hpp"

namespace lc::test {

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TestDir::TestDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  path_ = std::filesystem::temp_directory_path() /
          ("lc_fault_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

TestDir::~TestDir() {
  if (!::testing::Test::HasFailure()) {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
}

std::string FaultStack::sumocfg() const { return std::string(LC_SUMO_NET_DIR) + "/lane_change.sumocfg"; }

void FaultStack::SetUp() {
  dir_ = std::make_unique<TestDir>();
  sumo_port_ = free_tcp_port();
  start_sumo();
  bridge_port_ = free_tcp_port();
  std::vector<std::string> argv = {std::string(LC_BIN_DIR) + "/traci_bridge",
                                   "--sumo-port", std::to_string(sumo_port_),
                                   "--port", std::to_string(bridge_port_),
                                   "--sumocfg", sumocfg(),
                                   "--work-dir", (dir_->path() / "work").string(),
                                   "--sumo-log", (dir_->path() / "sumo.log").string(),
                                   "--sumo-reconnect-timeout-s", std::to_string(reconnect_timeout_s_)};
  for (const auto& a : extra_bridge_args()) argv.push_back(a);
  bridge_ = std::make_unique<ChildProcess>(argv, (dir_->path() / "bridge.log").string());
  ASSERT_TRUE(bridge_->wait_listening(bridge_port_, 30.0)) << "traci_bridge did not listen; see " << dir_->path();
}

void FaultStack::TearDown() {
  bridge_.reset();
  sumo_.reset();
  dir_.reset();
}

void FaultStack::start_sumo(bool wait) {
  sumo_ = std::make_unique<ChildProcess>(
      std::vector<std::string>{"sumo", "-c", sumocfg(), "--remote-port", std::to_string(sumo_port_), "--no-step-log",
                               "true"},
      (dir_->path() / "sumo.log").string());
  if (wait) {
    ASSERT_TRUE(sumo_->wait_listening(sumo_port_, 15.0)) << "sumo did not listen on " << sumo_port_;
  }
}

void FaultStack::kill_sumo() {
  ::kill(sumo_->pid(), SIGKILL);
  sumo_->stop(1.0);
}

EpisodeRun run_episode(EnvClient& client, const ResetParams& params, int max_steps) {
  StepResult obs = client.reset(params);
  EpisodeRun run;
  while (run.steps < max_steps && !obs.terminated && !obs.truncated) {
    const double a = std::clamp(0.5 * (13.0 - obs.state[kVEgo]) - (obs.state[kDF0] < 15.0 ? 3.0 : 0.0),
                                kAccelMinMps2, kAccelMaxMps2);
    obs = client.step(Action{a, kKeepLane});
    ++run.steps;
  }
  run.ended = obs.terminated || obs.truncated;
  return run;
}

}  // namespace lc::test
