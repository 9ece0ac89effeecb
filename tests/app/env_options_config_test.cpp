// env.accel_lag_alpha, env.jerk_weight, env.collision_cost, env.reward_collision, the shields (and how training
// learns from the longitudinal one) and eval.jerk_weight: defaults
// (the paper's behaviour), reading, writing and range checks.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

#include "env_types.hpp"
#include "run/train_config.hpp"
#include "temp_config_file.hpp"

namespace lc::app {
namespace {

// The message of load_config's error on this file text and these overrides ("" if it was accepted).
std::string load_error(const std::string& text, const std::vector<std::string>& overrides) {
  try {
    load_config(write_temp("lc_config_env_options.toml", text), overrides);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(EnvOptionsConfig, DefaultsAreTheResetDefaults) {
  for (const char* algorithm : {"pasac_pidlag", "pasac"}) {
    const TrainConfig c = default_config(algorithm);
    EXPECT_EQ(c.env.accel_lag_alpha, 1.0) << algorithm;
    EXPECT_EQ(c.env.jerk_weight, 0.005) << algorithm;
    EXPECT_EQ(c.env.accel_lag_alpha, ResetParams{}.accel_lag_alpha);
    EXPECT_EQ(c.env.jerk_weight, ResetParams{}.jerk_weight);
  }
  // A config without the keys (every run folder written before them) reads as the defaults.
  const TrainConfig old = load_config(write_temp("lc_config_env_options.toml", "[env]\ntime_limit_s = 200\n"), {});
  EXPECT_EQ(old.env.accel_lag_alpha, 1.0);
  EXPECT_EQ(old.env.jerk_weight, 0.005);
  const std::string text = to_toml(default_config("pasac_pidlag"));
  EXPECT_NE(text.find("\naccel_lag_alpha = 1.0\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\njerk_weight = 0.005\n"), std::string::npos) << text;
  EXPECT_LT(text.find("[env]"), text.find("\naccel_lag_alpha = "));
  EXPECT_LT(text.find("\naccel_lag_alpha = "), text.find("[train]"));
}

TEST(EnvOptionsConfig, OverridesAndFilesAreReadAndWrittenBack) {
  TrainConfig c = default_config("pasac");
  apply_overrides(c, {"env.accel_lag_alpha=0.1", "env.jerk_weight=0.05"});
  EXPECT_EQ(c.env.accel_lag_alpha, 0.1);
  EXPECT_EQ(c.env.jerk_weight, 0.05);
  const std::string text = to_toml(c);
  EXPECT_NE(text.find("\naccel_lag_alpha = 0.1\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\njerk_weight = 0.05\n"), std::string::npos) << text;
  const TrainConfig back = load_config(write_temp("lc_config_env_options.toml", text), {});
  EXPECT_EQ(back.env.accel_lag_alpha, 0.1);
  EXPECT_EQ(back.env.jerk_weight, 0.05);
  EXPECT_EQ(to_toml(back), text);
  // Integers are numbers; the edges of the ranges are accepted.
  const TrainConfig edges =
      load_config(write_temp("lc_config_env_options.toml", "[env]\naccel_lag_alpha = 1\njerk_weight = 0\n"), {});
  EXPECT_EQ(edges.env.accel_lag_alpha, 1.0);
  EXPECT_EQ(edges.env.jerk_weight, 0.0);
}

TEST(EnvOptionsConfig, OutOfRangeValuesAreRefusedNamingKeyRangeAndValue) {
  struct Case {
    std::string text;                    // file text
    std::vector<std::string> overrides;  // --set items
    std::string needle;                  // part of the message
  };
  const std::vector<Case> cases = {
      {"[env]\naccel_lag_alpha = 0\n", {}, "env.accel_lag_alpha must be a number in (0, 1] (1: no lag), got 0.0"},
      {"[env]\naccel_lag_alpha = 1.5\n", {}, "env.accel_lag_alpha must be a number in (0, 1] (1: no lag), got 1.5"},
      {"[env]\naccel_lag_alpha = -0.1\n", {}, "env.accel_lag_alpha must be a number in (0, 1]"},
      {"", {"env.accel_lag_alpha=nan"}, "env.accel_lag_alpha must be a number in (0, 1] (1: no lag), got nan"},
      {"", {"env.accel_lag_alpha=inf"}, "env.accel_lag_alpha must be a number in (0, 1]"},
      {"[env]\naccel_lag_alpha = \"0.1\"\n", {}, "env.accel_lag_alpha: expected a number"},
      {"[env]\njerk_weight = -0.005\n", {}, "env.jerk_weight must be a finite number >= 0, got -0.005"},
      {"", {"env.jerk_weight=inf"}, "env.jerk_weight must be a finite number >= 0, got inf"},
      {"", {"env.jerk_weight=-nan"}, "env.jerk_weight must be a finite number >= 0"},
      {"[env]\njerk_weight = true\n", {}, "env.jerk_weight: expected a number"},
      {"[agent]\njerk_weight = 0.05\n", {}, "unknown key agent.jerk_weight"},
      {"[env]\ncollision_cost = -1\n", {}, "env.collision_cost must be a finite number >= 0, got -1"},
      {"", {"env.collision_cost=nan"}, "env.collision_cost must be a finite number >= 0, got nan"},
      {"[eval]\njerk_weight = -0.1\n", {}, "eval.jerk_weight must be a finite number >= 0, got -0.1"},
      {"", {"shield.longitudinal_gap_m=-2"}, "shield.longitudinal_gap_m must be a finite number >= 0, got -2"},
      {"", {"shield.longitudinal_brake_mps2=0"}, "shield.longitudinal_brake_mps2 must be a finite number > 0, got 0"},
      {"", {"shield.longitudinal_brake_mps2=inf"}, "shield.longitudinal_brake_mps2 must be a finite number > 0, got inf"},
      {"", {"shield.lane_change_min_gap_m=-1"}, "shield.lane_change_min_gap_m must be a finite number >= 0, got -1"},
      {"", {"shield.lane_change_min_ttc_s=nan"}, "shield.lane_change_min_ttc_s must be a finite number >= 0, got nan"},
      {"[shield]\nlongitudinal = 1\n", {}, "shield.longitudinal: expected true or false"},
      {"", {"shield.longitudinal_replay=capped"},
       "shield.longitudinal_replay: unknown longitudinal_replay 'capped' (expected executed or proposed)"},
      {"[shield]\nlongitudinal_replay = true\n", {}, "shield.longitudinal_replay: expected a string"},
      {"", {"env.reward_collision=sometimes"},
       "env.reward_collision: unknown reward_collision 'sometimes' (expected auto, include or exclude)"},
      {"", {"shield.longitudinal_replay=proposed", "shield.longitudinal_penalty=-1"},
       "shield.longitudinal_penalty must be a finite number >= 0, got -1"},
      {"", {"shield.longitudinal_replay=proposed", "shield.longitudinal_penalty=inf"},
       "shield.longitudinal_penalty must be a finite number >= 0, got inf"},
      {"", {"shield.longitudinal_penalty=1"},
       "shield.longitudinal_penalty > 0 needs shield.longitudinal_replay = \"proposed\""},
  };
  for (const Case& c : cases) {
    const std::string m = load_error(c.text, c.overrides);
    EXPECT_NE(m.find(c.needle), std::string::npos) << "message: '" << m << "' for " << c.text;
  }
  // A config built in code is checked too.
  TrainConfig c = default_config("pasac_pidlag");
  c.env.accel_lag_alpha = std::numeric_limits<double>::denorm_min();  // the smallest alpha there is
  EXPECT_NO_THROW(validate(c));
  const TrainConfig tiny = load_config(write_temp("lc_config_env_options.toml", to_toml(c)), {});
  EXPECT_EQ(tiny.env.accel_lag_alpha, std::numeric_limits<double>::denorm_min()) << "written and read back";
  c.env.accel_lag_alpha = 0.0;
  EXPECT_THROW(validate(c), std::invalid_argument);
  c.env.accel_lag_alpha = 1.0;
  c.env.jerk_weight = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate(c), std::invalid_argument);
}

TEST(EnvOptionsConfig, ShieldCollisionCostAndEvaluationJerkWeightKeys) {
  const TrainConfig d = default_config("pasac_pidlag");
  EXPECT_FALSE(d.shield.longitudinal.enabled);
  EXPECT_EQ(d.env.collision_cost, 0.0);
  EXPECT_EQ(d.eval.jerk_weight, ResetParams{}.jerk_weight) << "the reported reward is the paper's by default";
  EXPECT_EQ(d.eval.longitudinal_shield, EvalLongitudinalShield::kPolicy);
  EXPECT_EQ(d.shield.longitudinal_replay, ShieldReplay::kExecuted);
  EXPECT_EQ(d.shield.longitudinal_penalty, 0.0);
  TrainConfig c = d;
  apply_overrides(c, {"shield.longitudinal=true", "shield.longitudinal_gap_m=3",
                      "shield.longitudinal_brake_mps2=1.5", "env.collision_cost=20", "eval.jerk_weight=0.05",
                      "eval.longitudinal_shield=true", "shield.longitudinal_replay=proposed",
                      "shield.longitudinal_penalty=0.5"});
  const std::string text = to_toml(c);
  const TrainConfig back = load_config(write_temp("lc_config_env_options.toml", text), {});
  EXPECT_TRUE(back.shield.longitudinal.enabled);
  EXPECT_EQ(back.shield.longitudinal.min_gap_m, 3.0);
  EXPECT_EQ(back.shield.longitudinal.brake_mps2, 1.5);
  EXPECT_EQ(back.env.collision_cost, 20.0);
  EXPECT_EQ(back.eval.jerk_weight, 0.05);
  EXPECT_EQ(back.eval.longitudinal_shield, EvalLongitudinalShield::kOn);
  EXPECT_EQ(back.shield.longitudinal_replay, ShieldReplay::kProposed);
  EXPECT_EQ(back.shield.longitudinal_penalty, 0.5);
  EXPECT_EQ(to_toml(back), text);
}

}  // namespace
}  // namespace lc::app
