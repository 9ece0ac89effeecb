// TTC agrees with SUMO's SSM device on the same trajectory.
#include <libsumo/libtraci.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "sumo_env_fixture.hpp"

namespace lc::test {
namespace {

// One conflict of the SSM output: times, ego x positions and TTC (NaN where SSM wrote NA).
struct SsmConflict {
  std::vector<double> time_s;     // SSM time stamps, s
  std::vector<double> ego_x_m;    // ego x position (the road runs along x from 0), m
  std::vector<double> ttc_s;      // TTC, s (NaN: not defined)
};

std::vector<std::string> split(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

SsmConflict read_conflict(const std::string& path, const std::string& foe) {
  std::ifstream in(path);
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string xml = buf.str();
  const auto start = xml.find("foe=\"" + foe + "\"");
  if (start == std::string::npos) return {};
  const auto end = xml.find("</conflict>", start);
  const std::string block = xml.substr(start, end - start);
  const auto values = [&](const std::string& tag) {
    std::smatch m;
    if (!std::regex_search(block, m, std::regex("<" + tag + " values=\"([^\"]*)\""))) return std::string();
    return m[1].str();
  };
  SsmConflict c;
  for (const auto& w : split(values("timeSpan"))) c.time_s.push_back(std::stod(w));
  for (const auto& w : split(values("egoPosition"))) c.ego_x_m.push_back(std::stod(w.substr(0, w.find(','))));
  for (const auto& w : split(values("TTCSpan"))) c.ttc_s.push_back(w == "NA" ? std::nan("") : std::stod(w));
  return c;
}

class SsmTest : public SumoEnvTest {};

TEST_F(SsmTest, LeaderTtcMatchesSsmDevice) {
  const std::string ssm_path = std::filesystem::temp_directory_path() /
                               ("lc_ssm_" + std::to_string(::getpid()) + ".xml");
  start(false, {"--device.ssm.explicit", "ego", "--device.ssm.measures", "TTC", "--device.ssm.thresholds",
                "1000", "--device.ssm.trajectories", "true", "--device.ssm.range", "200", "--device.ssm.file",
                ssm_path});
  StepResult r = env->reset(params(5, 15.0));
  const auto [leader, distance] = libtraci::Vehicle::getLeader("ego", 1000.0);
  ASSERT_FALSE(leader.empty());
  libtraci::Vehicle::setSpeed(leader, 4.0);
  struct Row {
    double t, x, ttc;
  };
  std::vector<Row> rows;
  for (int k = 0; k < 100 && !r.terminated; ++k) {
    r = env->step(Action{1.0, kKeepLane});
    if (libtraci::Vehicle::getLeader("ego", 200.0).first != leader) continue;
    rows.push_back({r.sim_time_s, r.ego_pos_m, r.ttc_leader_s});
  }
  env->close();
  for (int i = 0; i < 500 && sumo->proc.running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const SsmConflict c = read_conflict(ssm_path, leader);
  std::filesystem::remove(ssm_path);
  ASSERT_FALSE(c.time_s.empty()) << "no SSM conflict with " << leader;
  ASSERT_EQ(c.time_s.size(), c.ttc_s.size());
  ASSERT_EQ(c.time_s.size(), c.ego_x_m.size());
  int compared = 0, finite_both = 0;
  for (const Row& row : rows) {
    // SSM stamps a step's values with the step's begin time (one step before SUMO's time after it).
    for (size_t i = 0; i < c.time_s.size(); ++i) {
      if (std::abs(c.time_s[i] + 0.1 - row.t) > 1e-6) continue;
      ASSERT_NEAR(c.ego_x_m[i], row.x, 0.006) << "SSM row " << i << " is not the same step";
      ++compared;
      const bool ours_finite = std::isfinite(row.ttc);
      const bool ssm_finite = !std::isnan(c.ttc_s[i]);
      EXPECT_EQ(ours_finite, ssm_finite) << "t=" << row.t << " ours=" << row.ttc << " ssm=" << c.ttc_s[i];
      if (ours_finite && ssm_finite) {
        ++finite_both;
        EXPECT_NEAR(row.ttc, c.ttc_s[i], 0.006 + 1e-3 * row.ttc) << "t=" << row.t;
      }
    }
  }
  EXPECT_GE(compared, 20);
  EXPECT_GE(finite_both, 10);
}

}  // namespace
}  // namespace lc::test
