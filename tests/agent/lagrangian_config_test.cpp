// The multipliers' config keys of the agent program: pid.lambda_max, [lag] lambda_lr, [penalty] lambda and the
// two new algorithms are read, written (print-config, the run's config.toml) and checked, naming the key.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "run/train_config.hpp"
#include "temp_dir.hpp"

namespace lc::app {
namespace {

// Writes text to a file in this process's temp folder (removed when the process exits); returns its path.
std::string write_config(const std::string& name, const std::string& text) {
  const auto path = lc::test::process_temp_dir() / ("lc_lagrangian_" + name);
  std::ofstream(path) << text;
  return path.string();
}

bool contains(const std::string& text, const std::string& needle) { return text.find(needle) != std::string::npos; }

TEST(LagrangianConfig, DefaultsKeepTodaysBehaviourAndArePrinted) {
  for (const char* algorithm : {"pasac_pidlag", "pasac", "pasac_lag", "pasac_penalty"}) {
    const TrainConfig c = default_config(algorithm);
    EXPECT_EQ(agent::algorithm_name(c.agent.algorithm), algorithm);
    EXPECT_EQ(c.agent.pid.lambda_max, std::numeric_limits<double>::infinity());
    EXPECT_EQ(c.agent.lag.lambda_lr, 1e-4);
    EXPECT_EQ(c.agent.penalty.lambda, 1.0);
    const std::string text = to_toml(c);
    EXPECT_TRUE(contains(text, "\nlambda_max = inf\n")) << text;
    EXPECT_TRUE(contains(text, "\n[lag]\n")) << text;
    EXPECT_TRUE(contains(text, "\nlambda_lr = 0.0001\n")) << text;
    EXPECT_TRUE(contains(text, "\n[penalty]\n")) << text;
    EXPECT_TRUE(contains(text, "\n[penalty]\n# pasac_penalty: the fixed lambda")) << text;
    EXPECT_TRUE(contains(text, "d of every Lagrangian method")) << text;
    // The written defaults read back as the same config (inf included).
    EXPECT_EQ(to_toml(load_config(write_config("defaults.toml", text), {})), text) << algorithm;
  }
  EXPECT_FALSE(training_reward_includes_collision(default_config("pasac_lag")));
  EXPECT_FALSE(training_reward_includes_collision(default_config("pasac_penalty")));
  EXPECT_EQ(default_config("pasac-lag").agent.algorithm, agent::Algorithm::kPasacLag);
}

TEST(LagrangianConfig, SettingsAreReadWrittenAndReadBack) {
  TrainConfig c = default_config("pasac_lag");
  apply_overrides(c, {"pid.lambda_max=3.5", "lag.lambda_lr=0.002", "penalty.lambda=0.25", "pid.cost_limit=4"});
  EXPECT_EQ(c.agent.pid.lambda_max, 3.5);
  EXPECT_EQ(c.agent.lag.lambda_lr, 0.002);
  EXPECT_EQ(c.agent.penalty.lambda, 0.25);
  const std::string text = to_toml(c);
  EXPECT_TRUE(contains(text, "\nalgorithm = \"pasac_lag\"\n")) << text;
  EXPECT_TRUE(contains(text, "\nlambda_max = 3.5\n")) << text;
  EXPECT_TRUE(contains(text, "\nlambda_lr = 0.002\n")) << text;
  EXPECT_TRUE(contains(text, "\n[penalty]\n# ")) << text;
  const TrainConfig back = load_config(write_config("lag.toml", text), {});
  EXPECT_EQ(to_toml(back), text);
  EXPECT_EQ(back.agent.algorithm, agent::Algorithm::kPasacLag);
  EXPECT_EQ(back.agent.pid.lambda_max, 3.5);
  // A file of the new sections, and inf through --set.
  const TrainConfig file = load_config(
      write_config("penalty.toml", "[agent]\nalgorithm = \"pasac_penalty\"\n[penalty]\nlambda = 7\n[lag]\nlambda_lr = 1e-3\n"),
      {"pid.lambda_max=2", "pid.lambda_max=inf"});
  EXPECT_EQ(file.agent.algorithm, agent::Algorithm::kPasacPenalty);
  EXPECT_EQ(file.agent.penalty.lambda, 7.0);
  EXPECT_EQ(file.agent.lag.lambda_lr, 1e-3);
  EXPECT_EQ(file.agent.pid.lambda_max, std::numeric_limits<double>::infinity());
}

// load_config of text with overrides throws std::invalid_argument containing needle.
void expect_refused(const std::string& text, const std::vector<std::string>& overrides, const std::string& needle) {
  try {
    load_config(write_config("bad.toml", text), overrides);
    ADD_FAILURE() << "accepted; expected an error containing '" << needle << "'";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), needle)) << e.what();
  }
}

TEST(LagrangianConfig, BadValuesAreRefusedNamingTheKey) {
  expect_refused("[pid]\nlambda_max = -1\n", {}, "pid.lambda_max must be a number >= 0");
  expect_refused("[pid]\nlambda_max = nan\n", {}, "pid.lambda_max must be a number >= 0");
  expect_refused("[pid]\nlambda_max = 0.5\nlambda_init = 1.0\n", {}, "pid.lambda_max (0.500000) must be >= pid.lambda_init (1.000000)");
  expect_refused("", {"pid.lambda_max=\"big\""}, "pid.lambda_max: expected a number");
  expect_refused("[lag]\nlambda_lr = 0\n", {}, "lag.lambda_lr must be a finite number > 0");
  expect_refused("", {"lag.lambda_lr=inf"}, "lag.lambda_lr must be a finite number > 0");
  expect_refused("[penalty]\nlambda = -0.5\n", {}, "penalty.lambda must be a finite number >= 0");
  expect_refused("", {"penalty.lambda=inf"}, "penalty.lambda must be a finite number >= 0");
  expect_refused("[lag]\nlambda = 1\n", {}, "unknown key lag.lambda");
  expect_refused("[penalty]\nlambda_lr = 1\n", {}, "unknown key penalty.lambda_lr");
  expect_refused("[agent]\nalgorithm = \"sac_lag\"\n", {},
                 "unknown algorithm 'sac_lag' (expected pasac, pasac_pidlag, pasac_lag or pasac_penalty)");
}

}  // namespace
}  // namespace lc::app
