// Errors: clear EnvError codes, and the environment keeps working after a bad request.
#include <signal.h>

#include <cmath>
#include <functional>

#include "sumo_env_fixture.hpp"

namespace lc::test {
namespace {

class ErrorsTest : public SumoEnvTest {};

std::string code_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const EnvError& e) {
    return e.code;
  }
  return "no error";
}

TEST(ConnectError, NamesHostAndPort) {
  const int port = free_tcp_port();
  SumoEnvConfig config;
  config.sumo_port = port;
  config.connect_retries = 0;
  SumoEnvironment env(config);
  try {
    env.connect();
    FAIL() << "connect to a closed port must fail";
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "sumo_error");
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(port)), std::string::npos) << e.what();
  }
}

TEST_F(ErrorsTest, StepBeforeResetIsNotReset) {
  start();
  EXPECT_EQ(code_of([&] { env->step(Action{}); }), "not_reset");
}

TEST_F(ErrorsTest, BadResetAndStepInputsAreRejectedAndTheEnvGoesOn) {
  start();
  ResetParams bad = params(1, -3.0);
  EXPECT_EQ(code_of([&] { env->reset(bad); }), "bad_request");
  bad = params(1, 15.0);
  bad.time_limit_s = 0.0;
  EXPECT_EQ(code_of([&] { env->reset(bad); }), "bad_request");
  EXPECT_EQ(code_of([&] { env->reset(params(1, 500.0)); }), "bad_request");

  StepResult r = env->reset(params(1, 15.0));
  EXPECT_EQ(code_of([&] { env->step(Action{std::nan(""), kKeepLane}); }), "non_finite_action");
  EXPECT_EQ(code_of([&] { env->step(Action{INFINITY, kKeepLane}); }), "non_finite_action");
  EXPECT_EQ(code_of([&] { env->step(Action{0.0, 2}); }), "bad_request");
  // Nothing was applied: the episode goes on from where it was.
  r = env->step(Action{1.0, kKeepLane});
  EXPECT_EQ(r.episode_step, 1);
}

TEST_F(ErrorsTest, MissingScenarioFileIsNamed) {
  start();
  env->close();
  SumoEnvConfig config;
  config.sumo_port = sumo->port;
  config.sumocfg_path = work_dir + "/no_such.sumocfg";
  config.work_dir = work_dir;
  env = std::make_unique<SumoEnvironment>(config);
  try {
    env->reset(params(1, 15.0));
    FAIL() << "reset without a scenario must fail";
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "sumo_error");
    EXPECT_NE(std::string(e.what()).find("no_such.sumocfg"), std::string::npos) << e.what();
  }
}

TEST_F(ErrorsTest, SumoQuittingOnABadLoadArgumentIsASumoError) {
  start(false, {"--no-such-option", "1"});
  try {
    env->reset(params(1, 15.0));
    FAIL() << "reset with a bad SUMO argument must fail";
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "sumo_error");
    EXPECT_NE(std::string(e.what()).find("reset"), std::string::npos) << e.what();
  }
}

TEST_F(ErrorsTest, DeadSumoIsASumoError) {
  start();
  env->reset(params(1, 15.0));
  env->step(Action{});
  ::kill(sumo->proc.pid(), SIGKILL);
  sumo->proc.stop(1.0);
  try {
    for (int k = 0; k < 5; ++k) env->step(Action{});
    FAIL() << "steps on a dead SUMO must fail";
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "sumo_error");
    EXPECT_NE(std::string(e.what()).find("step"), std::string::npos) << e.what();
  }
  EXPECT_EQ(code_of([&] { env->step(Action{}); }), "not_reset");
  EXPECT_EQ(code_of([&] { env->reset(params(1, 15.0)); }), "sumo_error");
}

}  // namespace
}  // namespace lc::test
