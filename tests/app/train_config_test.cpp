// The agent program's config: defaults, files, overrides, errors, and the written config reading back.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "run/train_config.hpp"
#include "temp_config_file.hpp"

namespace lc::app {
namespace {

TEST(TrainConfig, DefaultsAreThePapers) {
  const TrainConfig c = default_config("pasac_pidlag");
  EXPECT_EQ(c.agent.algorithm, agent::Algorithm::kPasacPidLag);
  EXPECT_DOUBLE_EQ(c.agent.gamma, 0.99);
  EXPECT_DOUBLE_EQ(c.agent.pid.kp, 2e-6);
  EXPECT_EQ(c.train.total_steps, 400000);
  EXPECT_FALSE(training_reward_includes_collision(c));
  EXPECT_TRUE(training_reward_includes_collision(default_config("pasac")));
  EXPECT_EQ(c.env.ego_lane_change_mode, 0);
}

TEST(TrainConfig, WrittenConfigReadsBackIdentically) {
  TrainConfig c = default_config("pasac");
  apply_overrides(c, {"agent.actor_lr=0.00025", "pid.pid_form=incremental", "eval.densities=[12, 16.5]",
                      "agent.critic_hidden=[64, 32]", "train.overlap=false", "env.reward_collision=exclude"});
  const std::string path = write_temp("lc_config_roundtrip.toml", to_toml(c));
  const TrainConfig back = load_config(path, {});
  EXPECT_EQ(to_toml(back), to_toml(c));
  EXPECT_EQ(back.agent.algorithm, agent::Algorithm::kPasac);
  EXPECT_DOUBLE_EQ(back.agent.actor_lr, 0.00025);
  EXPECT_EQ(back.agent.pid.form, agent::PidForm::kIncremental);
  EXPECT_EQ(back.eval.densities, (std::vector<double>{12, 16.5}));
  EXPECT_EQ(back.agent.critic_hidden, (std::vector<int>{64, 32}));
  EXPECT_FALSE(back.train.overlap);
  EXPECT_FALSE(training_reward_includes_collision(back));
}

TEST(TrainConfig, CommittedConfigsLoad) {
  for (const char* name : {"pasac_pidlag", "pasac"}) {
    const TrainConfig c = load_config(std::string(LC_CONFIGS_DIR) + "/" + name + ".toml", {});
    EXPECT_EQ(to_toml(c), to_toml(default_config(name))) << name << ".toml differs from the built-in defaults";
  }
}

TEST(TrainConfig, RecommendedConfigsChangeOnlyTheirNamedKeys) {
  for (const auto& [name, algorithm] : {std::pair{"recommended", "pasac_pidlag"}, std::pair{"pasac_recommended", "pasac"}}) {
    TrainConfig c = load_config(std::string(LC_CONFIGS_DIR) + "/" + name + ".toml", {});
    EXPECT_EQ(agent::algorithm_name(c.agent.algorithm), algorithm) << name;
    EXPECT_TRUE(c.shield.longitudinal.enabled) << name;
    EXPECT_EQ(c.shield.longitudinal_replay, ShieldReplay::kProposed) << name;
    EXPECT_EQ(c.shield.longitudinal_penalty, 1.0) << name;
    EXPECT_EQ(c.env.ego_lane_change_mode, 512) << name;
    EXPECT_EQ(c.env.accel_lag_alpha, 0.2) << name;
    EXPECT_EQ(c.env.jerk_weight, 0.05) << name;
    EXPECT_TRUE(training_reward_includes_collision(c)) << name;
    // With those keys back at their defaults, the rest is the paper's configuration.
    c.shield.longitudinal.enabled = false;
    c.shield.longitudinal_replay = ShieldReplay::kExecuted;
    c.shield.longitudinal_penalty = 0.0;
    c.env.ego_lane_change_mode = 0;
    c.env.accel_lag_alpha = 1.0;
    c.env.jerk_weight = 0.005;
    c.env.reward_collision = RewardCollision::kAuto;
    EXPECT_EQ(to_toml(c), to_toml(default_config(algorithm))) << name;
  }
}

void expect_error(const std::string& text, const std::vector<std::string>& overrides, const std::string& needle) {
  const std::string path = write_temp("lc_config_bad.toml", text);
  try {
    load_config(path, overrides);
    FAIL() << "accepted; expected an error containing '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(TrainConfig, BadInputIsRefusedNamingTheKey) {
  expect_error("[agent]\ngama = 0.9\n", {}, "unknown key agent.gama");
  expect_error("[agnt]\ngamma = 0.9\n", {}, "unknown key agnt.gamma");
  expect_error("[agent]\ngamma = \"high\"\n", {}, "agent.gamma: expected a number");
  expect_error("[agent]\ngamma = 1.5\n", {}, "gamma must be in [0, 1]");
  expect_error("[pid]\npid_form = \"pd\"\n", {}, "unknown pid_form 'pd'");
  expect_error("[train]\nseed = -3\n", {}, "train.seed");
  expect_error("[env]\ndensity_veh_per_km = 0\n", {}, "env.density_veh_per_km");
  expect_error("[agent\n", {}, "config ");
  expect_error("", {"agent.nope=1"}, "unknown key agent.nope");
  expect_error("", {"gamma=1"}, "expected section.key=value");
  expect_error("", {"train.total_steps=ten"}, "train.total_steps: expected an integer");
  expect_error("", {"connection.reply_timeout_s=0"}, "connection.reply_timeout_s must be > 0");
  expect_error("", {"connection.step_timeout_s=0"}, "connection.step_timeout_s must be > 0");
  expect_error("", {"connection.reset_timeout_s=inf"}, "connection.reset_timeout_s must be > 0");
  expect_error("", {"connection.unreachable_limit_s=nan"}, "connection.unreachable_limit_s");
  expect_error("", {"connection.retry_initial_s=20"}, "connection.retry_initial_s must be > 0 and <= connection.retry_max_s");
  expect_error("", {"connection.timeout=3"}, "unknown key connection.timeout");
}

TEST(TrainConfig, StepsAndResetsWaitTheirOwnTimeoutWithinReplyTimeout) {
  TrainConfig c = load_config("", {});
  EXPECT_EQ(c.connection.step_wait_s(), 10.0);
  EXPECT_EQ(c.connection.reset_wait_s(), 120.0);
  c = load_config("", {"connection.reply_timeout_s=30"});  // an older config's one timeout bounds both
  EXPECT_EQ(c.connection.step_wait_s(), 10.0);
  EXPECT_EQ(c.connection.reset_wait_s(), 30.0);
  c = load_config("", {"connection.reply_timeout_s=4", "connection.reset_timeout_s=200"});
  EXPECT_EQ(c.connection.step_wait_s(), 4.0);
  EXPECT_EQ(c.connection.reset_wait_s(), 4.0);
  c = load_config("", {"connection.step_timeout_s=2.5", "connection.reset_timeout_s=90"});
  EXPECT_EQ(c.connection.step_wait_s(), 2.5);
  EXPECT_EQ(c.connection.reset_wait_s(), 90.0);
}

TEST(TrainConfig, EgoLaneChangeModeIsReadWrittenAndChecked) {
  TrainConfig c = default_config("pasac_pidlag");
  apply_overrides(c, {"env.ego_lane_change_mode=512"});
  EXPECT_EQ(c.env.ego_lane_change_mode, 512);
  EXPECT_NE(to_toml(c).find("\nego_lane_change_mode = 512\n"), std::string::npos) << to_toml(c);
  const TrainConfig back = load_config(write_temp("lc_config_mode.toml", to_toml(c)), {});
  EXPECT_EQ(back.env.ego_lane_change_mode, 512);
  EXPECT_EQ(load_config(write_temp("lc_config_mode.toml", "[env]\nego_lane_change_mode = 4095\n"), {})
                .env.ego_lane_change_mode, 4095);
  expect_error("[env]\nego_lane_change_mode = 4096\n", {}, "env.ego_lane_change_mode: expected an integer in [0, 4095], got 4096");
  expect_error("[env]\nego_lane_change_mode = -1\n", {}, "env.ego_lane_change_mode: expected an integer in [0, 4095], got -1");
  expect_error("[env]\nego_lane_change_mode = 4294967808\n", {}, "got 4294967808");  // not wrapped to 512
  expect_error("[env]\nego_lane_change_mode = 1.5\n", {}, "env.ego_lane_change_mode: expected an integer");
  expect_error("[env]\nego_lane_change_mode = \"512\"\n", {}, "env.ego_lane_change_mode: expected an integer");
  expect_error("", {"env.ego_lane_change_mode=nan"}, "env.ego_lane_change_mode");
  expect_error("[agent]\nego_lane_change_mode = 512\n", {}, "unknown key agent.ego_lane_change_mode");
  // A config built in code is checked too.
  c.env.ego_lane_change_mode = 5000;
  try {
    validate(c);
    ADD_FAILURE() << "mode 5000 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("env.ego_lane_change_mode must be an integer in [0, 4095]"), std::string::npos)
        << e.what();
  }
}

TEST(TrainConfig, LaneChangeHeadLossIsReadWrittenAndChecked) {
  EXPECT_EQ(default_config("pasac_pidlag").agent.lane_change_head_loss, agent::LaneChangeHeadLoss::kReverseKl);
  EXPECT_EQ(default_config("pasac").agent.lane_change_head_loss, agent::LaneChangeHeadLoss::kReverseKl);
  TrainConfig c = default_config("pasac_pidlag");
  EXPECT_NE(to_toml(c).find("\nlane_change_head_loss = \"reverse_kl\"\n"), std::string::npos);
  apply_overrides(c, {"agent.lane_change_head_loss=forward_kl"});
  EXPECT_EQ(c.agent.lane_change_head_loss, agent::LaneChangeHeadLoss::kForwardKl);
  const std::string text = to_toml(c);
  EXPECT_NE(text.find("\nlane_change_head_loss = \"forward_kl\"\n"), std::string::npos) << text;
  const TrainConfig back = load_config(write_temp("lc_config_head_loss.toml", text), {});
  EXPECT_EQ(back.agent.lane_change_head_loss, agent::LaneChangeHeadLoss::kForwardKl);
  EXPECT_EQ(to_toml(back), text);
  expect_error("[agent]\nlane_change_head_loss = \"kl\"\n", {},
               "agent.lane_change_head_loss: unknown lane_change_head_loss 'kl' (expected reverse_kl or forward_kl)");
  expect_error("[agent]\nlane_change_head_loss = 1\n", {}, "agent.lane_change_head_loss: expected a string");
}

TEST(TrainConfig, PidSmoothingAndPhaseInputAreReadWrittenAndChecked) {
  const TrainConfig d = default_config("pasac_pidlag");
  EXPECT_EQ(d.agent.pid.delta_p_ema_alpha, 0.0);
  EXPECT_EQ(d.agent.pid.delta_d_ema_alpha, 0.0);
  EXPECT_EQ(d.agent.pid.d_delay_updates, 1);
  EXPECT_EQ(d.agent.phase_input, agent::PhaseInput::kNone);
  TrainConfig c = d;
  apply_overrides(c, {"pid.delta_p_ema_alpha=0.95", "pid.delta_d_ema_alpha=0.9", "pid.d_delay_updates=10",
                      "agent.phase_input=countdown"});
  const std::string text = to_toml(c);
  EXPECT_NE(text.find("\nphase_input = \"countdown\"\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nd_delay_updates = 10\n"), std::string::npos) << text;
  const TrainConfig back = load_config(write_temp("lc_config_phase.toml", text), {});
  EXPECT_EQ(to_toml(back), text);
  EXPECT_EQ(back.agent.pid.delta_p_ema_alpha, 0.95);
  EXPECT_EQ(back.agent.pid.delta_d_ema_alpha, 0.9);
  EXPECT_EQ(back.agent.pid.d_delay_updates, 10);
  EXPECT_EQ(back.agent.phase_input, agent::PhaseInput::kCountdown);
  EXPECT_EQ(load_config(write_temp("lc_config_phase.toml", "[agent]\nphase_input = \"mask\"\n"), {}).agent.phase_input,
            agent::PhaseInput::kMask);
  expect_error("[agent]\nphase_input = \"blink\"\n", {}, "agent.phase_input: unknown phase_input 'blink'");
  expect_error("[agent]\nphase_input = 1\n", {}, "agent.phase_input: expected a string");
  expect_error("[pid]\nphase_input = \"mask\"\n", {}, "unknown key pid.phase_input");
  expect_error("", {"pid.delta_p_ema_alpha=1.0"}, "pid.delta_p_ema_alpha must be in [0, 1)");
  expect_error("", {"pid.delta_d_ema_alpha=-0.5"}, "pid.delta_d_ema_alpha must be in [0, 1)");
  expect_error("", {"pid.d_delay_updates=0"}, "pid.d_delay_updates: expected an integer in [1, 100000], got 0");
  expect_error("", {"pid.d_delay_updates=4294967297"}, "got 4294967297");  // not wrapped to 1
  expect_error("", {"pid.d_delay_updates=2.5"}, "pid.d_delay_updates: expected an integer");
}

TEST(TrainConfig, ErrorsSayHowToFixThem) {
  expect_error("[agent]\ngama = 0.9\n", {}, "agent print-config");
  expect_error("", {"train.total_steps=ten"}, "(environment steps to train for");
  expect_error("", {"train.total_steps=0"}, "fix the file or the --set override");
}

TEST(TrainConfig, ResumeIsExactByDefault) {
  EXPECT_TRUE(default_config("pasac_pidlag").train.checkpoint_buffer);
  EXPECT_TRUE(load_config(std::string(LC_CONFIGS_DIR) + "/pasac.toml", {}).train.checkpoint_buffer);
}

TEST(TrainConfig, MissingFileIsNamed) {
  try {
    load_config("/nonexistent/x.toml", {});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.toml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not found"), std::string::npos);
  }
}

}  // namespace
}  // namespace lc::app
