// env.accel_lag_alpha and env.jerk_weight: defaults (today's environment), reading, writing and range checks.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

#include "env_types.hpp"
#include "temp_config_file.hpp"
#include "train_config.hpp"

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

}  // namespace
}  // namespace lc::app
