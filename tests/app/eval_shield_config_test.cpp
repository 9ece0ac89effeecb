// eval.longitudinal_shield: its three values, the booleans of older configs (committed run configs among them), and
// the shields each value gives a policy trained with and without one.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "driving/eval_shields.hpp"
#include "env_types.hpp"
#include "temp_config_file.hpp"

namespace lc::app {
namespace {

EvalLongitudinalShield read_mode(const std::string& toml_value) {
  return load_config(write_temp("lc_eval_shield.toml", "[eval]\nlongitudinal_shield = " + toml_value + "\n"), {})
      .eval.longitudinal_shield;
}

TEST(EvalLongitudinalShieldKey, ReadsItsValuesAndTheOldBooleans) {
  EXPECT_EQ(default_config("pasac_pidlag").eval.longitudinal_shield, EvalLongitudinalShield::kPolicy);
  EXPECT_EQ(read_mode("\"policy\""), EvalLongitudinalShield::kPolicy);
  EXPECT_EQ(read_mode("\"on\""), EvalLongitudinalShield::kOn);
  EXPECT_EQ(read_mode("\"off\""), EvalLongitudinalShield::kOff);
  EXPECT_EQ(read_mode("false"), EvalLongitudinalShield::kPolicy) << "an older config's false";
  EXPECT_EQ(read_mode("true"), EvalLongitudinalShield::kOn) << "an older config's true";
  // --set, as eval.sh passes it: bare words and booleans.
  for (const auto& [set, mode] : std::vector<std::pair<std::string, EvalLongitudinalShield>>{
           {"off", EvalLongitudinalShield::kOff}, {"on", EvalLongitudinalShield::kOn},
           {"policy", EvalLongitudinalShield::kPolicy}, {"\"off\"", EvalLongitudinalShield::kOff},
           {"true", EvalLongitudinalShield::kOn}, {"false", EvalLongitudinalShield::kPolicy}}) {
    TrainConfig c = default_config("pasac_pidlag");
    apply_overrides(c, {"eval.longitudinal_shield=" + set});
    EXPECT_EQ(c.eval.longitudinal_shield, mode) << set;
    // Written back as its name, and read back the same.
    const std::string text = to_toml(c);
    EXPECT_NE(text.find("longitudinal_shield = \"" + eval_longitudinal_shield_name(mode) + "\""), std::string::npos);
    EXPECT_EQ(load_config(write_temp("lc_eval_shield_back.toml", text), {}).eval.longitudinal_shield, mode);
  }
  // Anything else is refused, naming the values.
  TrainConfig c = default_config("pasac_pidlag");
  try {
    apply_overrides(c, {"eval.longitudinal_shield=maybe"});
    ADD_FAILURE() << "accepted 'maybe'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("expected \"policy\", \"on\" or \"off\""), std::string::npos) << e.what();
  }
  EXPECT_THROW(apply_overrides(c, {"eval.longitudinal_shield=1"}), std::invalid_argument);
}

TEST(EvalLongitudinalShieldKey, CommittedRunConfigsWithTheOldBooleanLoad) {
  for (const char* run : {"pasac_s1", "pasac_pidlag_lcm512_s2", "recommended_no_lshield_s1", "recommended_s2"}) {
    const std::string path = std::string(LC_RESULTS_DIR) + "/seeds/runs/" + run + "/train/config.toml";
    const TrainConfig c = load_config(path, {});
    EXPECT_EQ(c.eval.longitudinal_shield, EvalLongitudinalShield::kPolicy) << path;
  }
}

// A policy with or without a longitudinal shield of its own (kept gap 3 m).
agent::Policy policy_with(bool own_shield) {
  agent::DrivingSettings d;
  d.longitudinal_shield.enabled = own_shield;
  d.longitudinal_shield.min_gap_m = 3.0;
  return agent::Policy(agent::nn::Mlp<float>({kStateDim, 4}),
                       agent::ObsNormalizer(std::vector<double>(kStateDim, -1.0), std::vector<double>(kStateDim, 1.0), false),
                       agent::HeadConstants{}, d);
}

TEST(EvalLongitudinalShieldKey, EachValueGivesTheShieldItNames) {
  TrainConfig c = default_config("pasac_pidlag");
  c.shield.longitudinal.min_gap_m = 12.0;  // the config's shield
  const agent::Policy shielded = policy_with(true), bare = policy_with(false);
  c.eval.longitudinal_shield = EvalLongitudinalShield::kPolicy;
  EXPECT_TRUE(eval_shields(c, shielded).longitudinal.enabled);
  EXPECT_EQ(eval_shields(c, shielded).longitudinal.min_gap_m, 3.0);
  EXPECT_FALSE(eval_shields(c, bare).longitudinal.enabled);
  c.eval.longitudinal_shield = EvalLongitudinalShield::kOn;
  EXPECT_EQ(eval_shields(c, shielded).longitudinal.min_gap_m, 3.0) << "its own stays";
  EXPECT_TRUE(eval_shields(c, bare).longitudinal.enabled);
  EXPECT_EQ(eval_shields(c, bare).longitudinal.min_gap_m, 12.0) << "the config's";
  c.eval.longitudinal_shield = EvalLongitudinalShield::kOff;
  EXPECT_FALSE(eval_shields(c, shielded).longitudinal.enabled) << "the learned actor alone";
  EXPECT_FALSE(eval_shields(c, bare).longitudinal.enabled);
  EXPECT_TRUE(own_shields(shielded).longitudinal.enabled) << "agent watch keeps the training's";
}

}  // namespace
}  // namespace lc::app
