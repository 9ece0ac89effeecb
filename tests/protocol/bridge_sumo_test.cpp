// The real traci_bridge executable over a real SUMO, reached with EnvClient and raw sockets:
// handshake, episodes with sane state and reward, bad input, SUMO dying mid-run.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>

#include "env_client.hpp"
#include "json_codec.hpp"
#include "raw_client.hpp"
#include "real_bridge.hpp"

namespace lc {
namespace {

using nlohmann::json;

void expect_sane(const StepResult& r) {
  for (int i = 0; i < kStateDim; ++i) ASSERT_TRUE(std::isfinite(r.state[i])) << kStateNames[i];
  for (int i : {kDF1, kDR1, kDF0, kDR0}) {
    EXPECT_GE(r.state[i], -1e-6) << kStateNames[i];
    EXPECT_LE(r.state[i], 200.0 + 1e-9) << kStateNames[i];
  }
  for (int i : {kVF1, kVR1, kVF0, kVR0, kVEgo}) {
    EXPECT_GE(r.state[i], 0.0) << kStateNames[i];
    EXPECT_LT(r.state[i], 40.0) << kStateNames[i];
  }
  EXPECT_GE(r.state[kAEgo], kAccelMinMps2 - 1e-6);
  EXPECT_LE(r.state[kAEgo], kAccelMaxMps2 + 1e-6);
  EXPECT_NEAR(r.reward, r.terms.total(), 1e-9);
  EXPECT_TRUE(r.cost == 0.0 || r.cost == 1.0);
  EXPECT_TRUE(r.ego_lane == 0 || r.ego_lane == 1);
  EXPECT_DOUBLE_EQ(r.state[kVEgo], r.ego_speed_mps);
  EXPECT_LE(r.terms.r_jerk, 0.0);
  EXPECT_LE(r.terms.r_dis, 0.0);
}

TEST_F(RealBridge, HandshakeAndHundredsOfSaneSteps) {
  EnvClient client;
  client.connect("127.0.0.1", bridge_port_);
  const EnvSpec spec = client.hello("bridge_sumo_test");
  EXPECT_NE(spec.sumo_version.find("1.15"), std::string::npos) << spec.sumo_version;
  EXPECT_FALSE(spec.bridge_version.empty());
  EXPECT_EQ(spec.protocol, 1);
  EXPECT_FALSE(spec.sublane);
  EXPECT_EQ(spec.lanes, 2);
  EXPECT_DOUBLE_EQ(spec.road_length_m, 1000.0);
  EXPECT_DOUBLE_EQ(spec.step_length_s, 0.1);
  EXPECT_EQ(spec.decision_period_steps, 10);
  EXPECT_DOUBLE_EQ(spec.accel_low_mps2, -9.8);
  EXPECT_DOUBLE_EQ(spec.accel_high_mps2, 5.0);
  EXPECT_DOUBLE_EQ(spec.ttc_threshold_s, 2.7);

  ResetParams params;
  params.seed = 5;
  StepResult obs = client.reset(params);
  EXPECT_EQ(obs.episode_step, 0);
  EXPECT_EQ(obs.reward, 0.0);
  EXPECT_NEAR(obs.ego_speed_mps, 8.33, 1e-6);
  expect_sane(obs);
  int steps = 0, decisions = 0, since_decision = 0, resets = 1;
  double last_time = obs.sim_time_s;
  while (steps < 400) {
    const bool decision_step = obs.lane_change_allowed;
    const Action action = scripted(obs, obs.episode_step);
    const StepResult next = client.step(action);
    ++steps;
    ASSERT_NO_FATAL_FAILURE(expect_sane(next));
    EXPECT_EQ(next.episode_step, obs.episode_step + 1);
    EXPECT_NEAR(next.sim_time_s - last_time, 0.1, 1e-6);
    EXPECT_NEAR(next.accel_commanded_mps2, action.accel_mps2, 1e-12);
    if (!decision_step) {
      EXPECT_FALSE(next.lane_change_executed) << "lane change on a non-decision step";
    }
    if (decision_step) {
      ++decisions;
      since_decision = 0;
    } else {
      EXPECT_LT(++since_decision, 10) << "no decision step for 10 steps";
    }
    last_time = next.sim_time_s;
    obs = next;
    if (obs.terminated || obs.truncated) {
      params.seed += 1;
      obs = client.reset(params);
      last_time = obs.sim_time_s;
      ++resets;
    }
  }
  EXPECT_GE(decisions, 400 / 10 - resets);
  EXPECT_LE(decisions, 400 / 10 + resets);
  client.close();
}

TEST_F(RealBridge, BadInputGetsErrorsAndTheBridgeServesOn) {
  {
    test::RawClient raw(bridge_port_);
    raw.send_frame("this is not json");
    auto reply = raw.read_frame();
    ASSERT_TRUE(reply);
    EXPECT_EQ(json::parse(*reply)["code"], "bad_json");
    raw.send_frame(R"({"type":"reset"})");
    reply = raw.read_frame();
    ASSERT_TRUE(reply);
    EXPECT_EQ(json::parse(*reply)["code"], "handshake_required");
    raw.send_frame(R"({"type":"hello","protocol":1,"client":"raw"})");
    ASSERT_TRUE(raw.read_frame());
    raw.send_frame(R"({"type":"step","accel":0,"lane_change":0})");
    reply = raw.read_frame();
    ASSERT_TRUE(reply);
    EXPECT_EQ(json::parse(*reply)["code"], "not_reset");
    raw.send_frame(R"({"type":"reset","seed":1})");
    reply = raw.read_frame(15.0);
    ASSERT_TRUE(reply);
    EXPECT_EQ(json::parse(*reply)["status"], "ok");
    raw.send_frame(R"({"type":"step","accel":NaN,"lane_change":0})");
    reply = raw.read_frame();
    ASSERT_TRUE(reply);
    EXPECT_EQ(json::parse(*reply)["code"], "non_finite_action");
    raw.send_frame(R"({"type":"warp"})");
    reply = raw.read_frame();
    ASSERT_TRUE(reply);
    EXPECT_EQ(json::parse(*reply)["code"], "unknown_type");
    const auto header = encode_frame_header(0x7fffffff);
    raw.send_bytes(std::string(reinterpret_cast<const char*>(header.data()), 4));
    reply = raw.read_frame();
    ASSERT_TRUE(reply);
    EXPECT_EQ(json::parse(*reply)["code"], "frame_too_large");
    EXPECT_TRUE(raw.closed_by_peer());
  }
  EnvClient client;
  client.connect("127.0.0.1", bridge_port_);
  client.hello("after bad input");
  StepResult obs = client.reset(ResetParams{});
  for (int i = 0; i < 20 && !obs.terminated && !obs.truncated; ++i) obs = client.step(scripted(obs, i));
  EXPECT_GE(obs.episode_step, 1);
  EXPECT_TRUE(bridge_->running());
  client.close();
  EXPECT_EQ(bridge_->stop(5.0), 0) << "traci_bridge did not exit cleanly on SIGTERM";
}

TEST_F(RealBridge, SumoDyingMidRunIsSumoErrorAndTheBridgeStillAnswers) {
  EnvClient client;
  client.connect("127.0.0.1", bridge_port_);
  client.hello("kill test");
  StepResult obs = client.reset(ResetParams{});
  for (int i = 0; i < 30; ++i) obs = client.step(scripted(obs, i));
  sumo_->proc.stop(0.5);
  std::string code;
  try {
    client.step(scripted(obs, 30));
  } catch (const EnvError& e) {
    code = e.code;
  }
  EXPECT_EQ(code, "sumo_error");
  try {
    client.step(Action{0.0, 0});
    ADD_FAILURE() << "step accepted after sumo_error";
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "not_reset");
  }
  // The bridge answers: spec works, a reset reports that SUMO is gone.
  EXPECT_NE(client.spec().sumo_version.find("1.15"), std::string::npos);
  try {
    client.reset(ResetParams{});
    ADD_FAILURE() << "reset without SUMO succeeded";
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "sumo_error");
  }
  client.close();
  EXPECT_TRUE(bridge_->running());
  EnvClient next;
  next.connect("127.0.0.1", bridge_port_);
  EXPECT_NO_THROW(next.hello("after SUMO died"));
}

}  // namespace
}  // namespace lc

namespace lc {
namespace {

TEST(TraciBridgeExecutable, NoSumoIsAClearErrorNamingHostAndPort) {
  const int sumo_port = test::free_tcp_port();
  const std::string log =
      (std::filesystem::temp_directory_path() / ("lc_no_sumo_" + std::to_string(::getpid()) + ".log")).string();
  test::ChildProcess bridge({std::string(LC_BIN_DIR) + "/traci_bridge", "--sumo-port", std::to_string(sumo_port),
                             "--port", std::to_string(test::free_tcp_port()), "--sumo-connect-retries", "1"},
                            log);
  for (int i = 0; i < 200 && bridge.running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(bridge.stop(), 1);
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("[error]"), std::string::npos) << text;
  EXPECT_NE(text.find("127.0.0.1:" + std::to_string(sumo_port)), std::string::npos) << text;
  std::filesystem::remove(log);
}

}  // namespace
}  // namespace lc
