// Test fixture: a real SUMO and the real traci_bridge executable connected to it, on free ports.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>

#include "child_process.hpp"
#include "env_types.hpp"

namespace lc {

// A SUMO and a traci_bridge connected to it, on free ports, logs in a per-test directory.
class RealBridge : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("lc_bridge_sumo_test_" + std::to_string(::getpid()) + "_" + info->name());
    std::filesystem::create_directories(dir_);
    sumo_ = std::make_unique<test::SumoProcess>(std::string(LC_SUMO_NET_DIR) + "/lane_change.sumocfg",
                                                std::vector<std::string>{}, (dir_ / "sumo.log").string());
    bridge_port_ = test::free_tcp_port();
    bridge_ = std::make_unique<test::ChildProcess>(
        std::vector<std::string>{std::string(LC_BIN_DIR) + "/traci_bridge", "--sumo-port",
                                 std::to_string(sumo_->port), "--port", std::to_string(bridge_port_), "--work-dir",
                                 (dir_ / "work").string(), "--sumo-reconnect-timeout-s", "1"},
        (dir_ / "bridge.log").string());
    ASSERT_TRUE(bridge_->wait_listening(bridge_port_, 30.0)) << "traci_bridge did not listen; see " << dir_;
  }
  void TearDown() override {
    bridge_.reset();
    sumo_.reset();
    if (!HasFailure()) std::filesystem::remove_all(dir_);
  }

  // A speed-keeping controller: towards 13 m/s, brake when close; a lane change every 5th decision.
  static Action scripted(const StepResult& obs, int step) {
    double a = 0.5 * (13.0 - obs.state[kVEgo]) - (obs.state[kDF0] < 15.0 ? 3.0 : 0.0);
    a = std::clamp(a, kAccelMinMps2, kAccelMaxMps2);
    return Action{a, obs.lane_change_allowed && (step / 10) % 5 == 2 ? kChangeLane : kKeepLane};
  }

  std::filesystem::path dir_;
  std::unique_ptr<test::SumoProcess> sumo_;
  int bridge_port_ = 0;
  std::unique_ptr<test::ChildProcess> bridge_;
};

}  // namespace lc
