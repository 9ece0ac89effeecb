// The config's layout: one table per owner ([shield] for both shields and their training treatment, [env] for what
// the episodes are), the old names of the keys that moved (key_aliases()) read as the new ones from files and --set,
// the string options as enums, the algorithm deciding no other default, and every committed config (configs/ and the
// run folders under results/) loading and reading back the same from its new layout.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "run/train_config.hpp"
#include "temp_config_file.hpp"

namespace lc::app {
namespace {

namespace fs = std::filesystem;

// The message of load_config's error on this file text and these overrides ("" if it was accepted).
std::string load_error(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    load_config(write_temp("lc_config_layout.toml", text), overrides);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// "section.key" of every key line of a to_toml() text.
std::set<std::string> keys_of(const std::string& toml) {
  std::set<std::string> keys;
  std::istringstream lines(toml);
  std::string line, section;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line[0] == '[') {
      section = line.substr(1, line.size() - 2);
      continue;
    }
    keys.insert(section + "." + line.substr(0, line.find(" = ")));
  }
  return keys;
}

// A value other than the default for a key that moved, as a --set literal.
std::string changed_value(const std::string& new_key) {
  if (new_key == "shield.lane_change" || new_key == "shield.longitudinal") return "true";
  if (new_key == "shield.longitudinal_replay") return "proposed";
  return "3.5";
}

TEST(ConfigLayout, TheAliasTableMapsOldKeysThatNoLongerExistToKeysThatDo) {
  const std::set<std::string> keys = keys_of(to_toml(default_config("pasac_pidlag")));
  ASSERT_EQ(key_aliases().size(), 8U);
  std::set<std::string> targets;
  for (const auto& [old_key, new_key] : key_aliases()) {
    EXPECT_EQ(keys.count(old_key), 0U) << old_key << " is still written";
    EXPECT_EQ(keys.count(new_key), 1U) << new_key << " is not a key";
    EXPECT_TRUE(targets.insert(new_key).second) << new_key << " has two old names";
    EXPECT_EQ(new_key.rfind("shield.", 0), 0U) << new_key;
  }
}

TEST(ConfigLayout, EachOldNameReadsAsItsNewNameInFilesAndOverrides) {
  for (const auto& [old_key, new_key] : key_aliases()) {
    // The penalty needs the proposed acceleration in the replay; give both forms the same.
    const std::vector<std::string> extra =
        new_key == "shield.longitudinal_penalty" ? std::vector<std::string>{"shield.longitudinal_replay=proposed"}
                                                 : std::vector<std::string>{};
    const std::string value = changed_value(new_key);
    std::vector<std::string> with_new = extra, with_old = extra;
    with_new.push_back(new_key + "=" + value);
    with_old.push_back(old_key + "=" + value);
    const std::string expected = to_toml(load_config("", with_new));
    EXPECT_NE(expected, to_toml(load_config("", extra))) << new_key << ": the test value is the default";
    EXPECT_EQ(to_toml(load_config("", with_old)), expected) << "--set " << old_key;
    // A file of the old layout.
    const auto dot = old_key.find('.');
    const std::string literal = value == "proposed" ? "\"proposed\"" : value;
    const std::string file = "[" + old_key.substr(0, dot) + "]\n" + old_key.substr(dot + 1) + " = " + literal + "\n";
    EXPECT_EQ(to_toml(load_config(write_temp("lc_config_layout_old.toml", file), extra)), expected) << file;
  }
}

TEST(ConfigLayout, AKeyGivenUnderBothNamesIsRefusedAndErrorsNameBoth) {
  const std::string twice = load_error("[agent]\nlongitudinal_shield = true\n[shield]\nlongitudinal = false\n");
  EXPECT_NE(twice.find("shield.longitudinal is given twice"), std::string::npos) << twice;
  EXPECT_NE(twice.find("agent.longitudinal_shield (now shield.longitudinal)"), std::string::npos) << twice;
  // A later --set of either name overrides the file, as for any key.
  const TrainConfig c = load_config(write_temp("lc_config_layout.toml", "[shield]\nlongitudinal = true\n"),
                                    {"agent.longitudinal_shield=false"});
  EXPECT_FALSE(c.shield.longitudinal.enabled);
  const std::string bad = load_error("[agent]\nlongitudinal_shield_replay = \"capped\"\n");
  EXPECT_NE(bad.find("agent.longitudinal_shield_replay (now shield.longitudinal_replay): unknown longitudinal_replay "
                     "'capped' (expected executed or proposed)"),
            std::string::npos)
      << bad;
  EXPECT_NE(load_error("", {"agent.shield_min_gap_m=-1"}).find("shield.lane_change_min_gap_m must be a finite number >= 0"),
            std::string::npos);
  EXPECT_NE(load_error("[shield]\nlongitudinal_shield = true\n").find("unknown key shield.longitudinal_shield"),
            std::string::npos);
}

TEST(ConfigLayout, EachTableIsWrittenByItsOwner) {
  TrainConfig c = default_config("pasac_pidlag");
  c.shield.lane_change.enabled = true;
  c.shield.longitudinal.brake_mps2 = 0.75;
  c.shield.longitudinal_replay = ShieldReplay::kProposed;
  c.shield.longitudinal_penalty = 0.25;
  c.env.ego_lane_change_mode = 512;
  c.env.accel_lag_alpha = 0.3;
  c.env.reward_collision = RewardCollision::kInclude;
  const std::string text = to_toml(c);
  const auto in_table = [&](const std::string& table, const std::string& line) {
    const auto begin = text.find("\n[" + table + "]\n");
    const auto end = text.find("\n[", begin + 1);
    const auto at = text.find("\n" + line + "\n", begin);
    return begin != std::string::npos && at != std::string::npos && at < end;
  };
  EXPECT_TRUE(in_table("shield", "lane_change = true")) << text;
  EXPECT_TRUE(in_table("shield", "longitudinal_brake_mps2 = 0.75")) << text;
  EXPECT_TRUE(in_table("shield", "longitudinal_replay = \"proposed\"")) << text;
  EXPECT_TRUE(in_table("shield", "longitudinal_penalty = 0.25")) << text;
  EXPECT_TRUE(in_table("env", "ego_lane_change_mode = 512")) << text;
  EXPECT_TRUE(in_table("env", "accel_lag_alpha = 0.3")) << text;
  EXPECT_TRUE(in_table("env", "reward_collision = \"include\"")) << text;
  EXPECT_FALSE(in_table("agent", "lane_change_shield = true")) << "an old name is written";
  EXPECT_TRUE(in_table("eval", "lane_change_shield = false")) << "eval.lane_change_shield is evaluation's own";
  // The learner keeps what its files carry, from the tables that own them.
  const agent::DrivingSettings d = driving_settings(c);
  EXPECT_TRUE(d.lane_change_shield.enabled);
  EXPECT_EQ(d.longitudinal_shield.brake_mps2, 0.75);
  EXPECT_EQ(d.ego_lane_change_mode, 512);
  EXPECT_EQ(d.accel_lag_alpha, 0.3);
}

TEST(ConfigLayout, StringOptionsAreEnumsWithNames) {
  for (const auto r : {ShieldReplay::kExecuted, ShieldReplay::kProposed})
    EXPECT_EQ(parse_shield_replay(shield_replay_name(r)), r);
  for (const auto r : {RewardCollision::kAuto, RewardCollision::kInclude, RewardCollision::kExclude})
    EXPECT_EQ(parse_reward_collision(reward_collision_name(r)), r);
  EXPECT_THROW(parse_shield_replay("Executed"), std::invalid_argument);
  try {
    parse_reward_collision("yes");
    ADD_FAILURE() << "accepted 'yes'";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "unknown reward_collision 'yes' (expected auto, include or exclude)");
  }
  TrainConfig c = default_config("pasac_pidlag");
  apply_overrides(c, {"env.reward_collision=include", "shield.longitudinal_replay=proposed"});
  EXPECT_EQ(c.env.reward_collision, RewardCollision::kInclude);
  EXPECT_EQ(c.shield.longitudinal_replay, ShieldReplay::kProposed);
  EXPECT_TRUE(training_reward_includes_collision(c));
  c.env.reward_collision = RewardCollision::kAuto;
  EXPECT_FALSE(training_reward_includes_collision(c)) << "auto: PASAC-PIDLag leaves r_collision out";
}

TEST(ConfigLayout, TheAlgorithmChoosesTheLearnerAndNoOtherDefault) {
  const std::string reference = to_toml(default_config("pasac_pidlag"));
  for (const char* algorithm : {"pasac", "pasac_lag", "pasac_penalty"}) {
    std::string text = to_toml(default_config(algorithm));
    const std::string line = std::string("\nalgorithm = \"") + algorithm + "\"\n";
    ASSERT_NE(text.find(line), std::string::npos) << algorithm;
    text.replace(text.find(line), line.size(), "\nalgorithm = \"pasac_pidlag\"\n");
    EXPECT_EQ(text, reference) << algorithm;
    // A file naming the algorithm after the other keys reads the same as one naming it first.
    const TrainConfig late = load_config(
        write_temp("lc_config_layout.toml", std::string("[env]\njerk_weight = 0.05\n[agent]\nalgorithm = \"") +
                                                algorithm + "\"\n"),
        {});
    EXPECT_EQ(agent::algorithm_name(late.agent.algorithm), algorithm);
    EXPECT_EQ(late.env.jerk_weight, 0.05);
  }
}

// configs/**/*.toml and every run folder's config.toml under results/.
std::vector<fs::path> committed_configs() {
  std::vector<fs::path> out;
  for (const char* root : {LC_CONFIGS_DIR, LC_RESULTS_DIR})
    for (const auto& entry : fs::recursive_directory_iterator(root)) {
      const fs::path& p = entry.path();
      if (!entry.is_regular_file() || p.extension() != ".toml") continue;
      if (std::string(root) == LC_RESULTS_DIR && p.filename() != "config.toml") continue;  // sweep files are not configs
      out.push_back(p);
    }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(ConfigLayout, EveryCommittedConfigLoadsAndReadsBackTheSameFromItsNewLayout) {
  const std::vector<fs::path> files = committed_configs();
  EXPECT_GE(files.size(), 55U) << "configs/ and the run configs under results/";
  int old_layout = 0;
  for (const fs::path& p : files) {
    TrainConfig c;
    ASSERT_NO_THROW(c = load_config(p.string(), {})) << p;
    std::ifstream in(p);
    const std::string original((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (original.find("longitudinal_shield_") != std::string::npos || original.find("\nlane_change_shield") != std::string::npos)
      ++old_layout;
    const std::string text = to_toml(c);
    EXPECT_EQ(to_toml(load_config(write_temp("lc_config_layout_back.toml", text), {})), text) << p;
  }
  EXPECT_GE(old_layout, 50) << "the run configs under results/ were written in the old layout";
}

}  // namespace
}  // namespace lc::app
