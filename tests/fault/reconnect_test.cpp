// SUMO killed under a running bridge: the step that hits the dead SUMO is a sumo_error saying what
// libtraci said, and once SUMO runs again on the same port the next reset reconnects and serves.
#include <signal.h>

#include <chrono>
#include <future>
#include <thread>

#include "env_client.hpp"
#include "fault_stack.hpp"

namespace lc::test {
namespace {

using Clock = std::chrono::steady_clock;

// The EnvError a call throws ("" code if it throws none).
template <class F>
EnvError error_of(F&& f) {
  try {
    f();
  } catch (const EnvError& e) {
    return e;
  }
  return EnvError("", "no error");
}

ResetParams params(std::uint64_t seed, double time_limit_s = 20.0) {
  ResetParams p;
  p.seed = seed;
  p.time_limit_s = time_limit_s;
  return p;
}

class SumoKilled : public FaultStack {};

TEST_F(SumoKilled, MidEpisodeStepIsSumoErrorAndTheNextResetOnTheSameConnectionServesAFullEpisode) {
  EnvClient client;
  client.connect("127.0.0.1", bridge_port_);
  client.hello("fault_test");
  StepResult obs = client.reset(params(3));
  for (int i = 0; i < 25; ++i) obs = client.step(Action{0.5, kKeepLane});
  kill_sumo();

  const EnvError step_error = error_of([&] { client.step(Action{0.5, kKeepLane}); });
  EXPECT_EQ(step_error.code, "sumo_error") << step_error.what();
  const std::string message = step_error.what();
  EXPECT_NE(message.find("step"), std::string::npos) << message;
  EXPECT_NE(message.find("lost"), std::string::npos) << message;
  EXPECT_NE(message.find("127.0.0.1:" + std::to_string(sumo_port_)), std::string::npos) << message;
  EXPECT_NE(message.find((dir_->path() / "sumo.log").string()), std::string::npos) << "names SUMO's log: " << message;
  EXPECT_EQ(error_of([&] { client.step(Action{}); }).code, "not_reset");

  start_sumo();
  const EpisodeRun run = run_episode(client, params(4));
  EXPECT_TRUE(run.ended) << "the episode runs to its end (200 steps at most: 20 s)";
  EXPECT_GE(run.steps, 100);
  EXPECT_LE(run.steps, 200);
  // A new connection is served too, by the same bridge process.
  client.close();
  EnvClient next;
  next.connect("127.0.0.1", bridge_port_);
  next.hello("after reconnect");
  EXPECT_EQ(run_episode(next, params(5), 50).steps, 50);
  EXPECT_TRUE(bridge_->running());
  EXPECT_NE(read_text(dir_->path() / "bridge.log").find("reconnecting to SUMO"), std::string::npos);
}

TEST_F(SumoKilled, AResetWaitsForSumoToComeBackOnTheSamePort) {
  EnvClient client;
  client.connect("127.0.0.1", bridge_port_);
  client.hello("fault_test");
  client.reset(params(1));
  client.step(Action{});
  kill_sumo();
  EXPECT_EQ(error_of([&] { client.step(Action{}); }).code, "sumo_error");
  // The reset is sent while no SUMO runs; SUMO comes back 1.5 s later (as a supervisor would bring it).
  const auto sent = Clock::now();
  auto reset = std::async(std::launch::async, [&] { return client.reset(params(2)); });
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  start_sumo(false);
  const StepResult obs = reset.get();
  const double waited_s = std::chrono::duration<double>(Clock::now() - sent).count();
  EXPECT_GE(waited_s, 1.5);
  EXPECT_EQ(obs.episode_step, 0);
  EXPECT_EQ(client.step(Action{0.5, kKeepLane}).episode_step, 1);
  EXPECT_NE(read_text(dir_->path() / "bridge.log").find("reconnecting to SUMO"), std::string::npos);
}

class SumoGone : public FaultStack {
 protected:
  SumoGone() { reconnect_timeout_s_ = 1.0; }
};

TEST_F(SumoGone, AResetAfterTheReconnectTimeoutIsSumoErrorNamingThePortAndTheBridgeServesOn) {
  EnvClient client;
  client.connect("127.0.0.1", bridge_port_);
  client.hello("fault_test");
  client.reset(params(1));
  kill_sumo();
  EXPECT_EQ(error_of([&] { client.step(Action{}); }).code, "sumo_error");
  const EnvError reset_error = error_of([&] { client.reset(params(1)); });
  EXPECT_EQ(reset_error.code, "sumo_error");
  const std::string message = reset_error.what();
  EXPECT_NE(message.find("not back after 1.0 s"), std::string::npos) << message;
  EXPECT_NE(message.find("--remote-port " + std::to_string(sumo_port_)), std::string::npos) << message;
  // Still answering: spec, and after SUMO is back, episodes (several reconnect rounds in a row).
  EXPECT_FALSE(client.spec().sumo_version.empty());
  for (int round = 0; round < 3; ++round) {
    start_sumo();
    EXPECT_EQ(run_episode(client, params(10 + round), 30).steps, 30) << "round " << round;
    kill_sumo();
    EXPECT_EQ(error_of([&] { client.step(Action{}); }).code, "sumo_error") << "round " << round;
  }
  start_sumo();
  EXPECT_EQ(run_episode(client, params(20), 30).steps, 30);
  EXPECT_TRUE(bridge_->running());
}

TEST_F(SumoKilled, SigtermStopsABridgeWaitingForSumo) {
  EnvClient client;
  client.connect("127.0.0.1", bridge_port_);
  client.hello("fault_test");
  client.reset(params(1));
  kill_sumo();
  auto reset = std::async(std::launch::async, [&] { return error_of([&] { client.reset(params(2)); }); });
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const auto stopped = Clock::now();
  EXPECT_EQ(bridge_->stop(10.0), 0) << "the bridge exits cleanly on SIGTERM while a reset waits for SUMO";
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - stopped).count(), 3.0);
  const EnvError e = reset.get();
  EXPECT_TRUE(e.code == "sumo_error" || e.code == "connection") << e.code << ": " << e.what();
}

}  // namespace
}  // namespace lc::test
