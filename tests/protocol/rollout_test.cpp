// The rollout executable against the real bridge: exit status, summary output, CSV columns and rows.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "real_bridge.hpp"

namespace lc {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) fields.push_back(field);
  return fields;
}

// Runs argv to completion (timeout_s at most); returns its exit status.
int run_to_end(const std::vector<std::string>& argv, const std::string& log, double timeout_s) {
  test::ChildProcess child(argv, log);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (child.running() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_FALSE(child.running()) << argv[0] << " did not finish in " << timeout_s << " s";
  return child.stop();
}

TEST_F(RealBridge, RolloutWritesOneRowPerObservation) {
  const std::string csv_path = (dir_ / "out" / "steps.csv").string();
  const std::string log = (dir_ / "rollout.log").string();
  const int status = run_to_end({std::string(LC_BIN_DIR) + "/rollout", "--bridge",
                                 "127.0.0.1:" + std::to_string(bridge_port_), "--episodes", "2", "--controller",
                                 "constant", "--accel", "0.3", "--seed", "11", "--max-steps", "60", "--out", csv_path},
                                log, 60.0);
  ASSERT_EQ(status, 0) << "see " << log;

  std::ifstream csv(csv_path);
  ASSERT_TRUE(csv) << csv_path;
  std::string line;
  std::getline(csv, line);
  const auto header = split(line);
  const std::vector<std::string> expected = {
      "episode", "seed", "step", "sim_time_s", "v_F1", "d_F1", "v_R1", "d_R1", "v_F0", "d_F0", "v_R0", "d_R0",
      "v_ego", "a_ego", "accel_commanded_mps2", "lane_change_commanded", "lane_change_used", "accel_executed_mps2",
      "lane_change_executed", "r_lc", "r_spd", "r_dis", "r_collision", "r_jerk", "reward", "cost", "ttc_leader_s",
      "ttc_follower_s", "collided", "terminated", "truncated", "lane_change_allowed", "ego_lane", "ego_pos_m",
      "ego_speed_mps"};
  ASSERT_EQ(header, expected);
  const auto col = [&](const char* name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  std::map<int, int> rows_per_episode;
  std::map<int, bool> ended_early;
  int expected_step = 0, last_episode = -1;
  while (std::getline(csv, line)) {
    const auto f = split(line);
    ASSERT_EQ(f.size(), header.size()) << line;
    const int episode = std::stoi(f[col("episode")]);
    if (episode != last_episode) {
      expected_step = 0;
      last_episode = episode;
    }
    EXPECT_EQ(std::stoi(f[col("seed")]), 11 + episode);
    EXPECT_EQ(std::stoi(f[col("step")]), expected_step++);
    if (expected_step > 1) {
      EXPECT_EQ(std::stod(f[col("accel_commanded_mps2")]), 0.3);
    }
    EXPECT_EQ(f[col("lane_change_commanded")], "0");
    ++rows_per_episode[episode];
    if (f[col("terminated")] == "1" || f[col("truncated")] == "1") ended_early[episode] = true;
  }
  ASSERT_EQ(rows_per_episode.size(), 2u);
  for (const auto& [episode, rows] : rows_per_episode) {
    if (ended_early[episode])
      EXPECT_LE(rows, 61);
    else
      EXPECT_EQ(rows, 61) << "episode " << episode << ": reset row + 60 steps";
  }

  std::ifstream out(log);
  const std::string text((std::istreambuf_iterator<char>(out)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("episode 0 seed 11:"), std::string::npos) << text;
  EXPECT_NE(text.find("episode 1 seed 12:"), std::string::npos) << text;
  EXPECT_NE(text.find("total: episodes=2"), std::string::npos) << text;
}

TEST_F(RealBridge, PythonClientDrivesTheBridge) {
  const std::string log = (dir_ / "python_client.log").string();
  const int status = run_to_end({"/usr/bin/python3", std::string(LC_ROLLOUT_DIR) + "/python/lc_bridge.py", "--bridge",
                                 "127.0.0.1:" + std::to_string(bridge_port_), "--steps", "120", "--seed", "4"},
                                log, 60.0);
  std::ifstream out(log);
  const std::string text((std::istreambuf_iterator<char>(out)), std::istreambuf_iterator<char>());
  ASSERT_EQ(status, 0) << text;
  EXPECT_NE(text.find("steps=120 "), std::string::npos) << text;
  EXPECT_NE(text.find("state_dim=10 "), std::string::npos) << text;
  EXPECT_NE(text.find("nan_step=non_finite_action"), std::string::npos) << text;
}

TEST_F(RealBridge, RolloutReportsAnUnreachableBridge) {
  const std::string log = (dir_ / "rollout_bad.log").string();
  const int status = run_to_end({std::string(LC_BIN_DIR) + "/rollout", "--bridge",
                                 "127.0.0.1:" + std::to_string(test::free_tcp_port()), "--connect-timeout", "0.3",
                                 "--out", (dir_ / "bad.csv").string()},
                                log, 30.0);
  EXPECT_EQ(status, 1);
  std::ifstream out(log);
  const std::string text((std::istreambuf_iterator<char>(out)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("cannot connect to the bridge"), std::string::npos) << text;
}

}  // namespace
}  // namespace lc
