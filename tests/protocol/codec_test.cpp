// JSON codec of the bridge protocol: round trips, defaults, bad fields, non-finite numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "json_codec.hpp"

namespace lc {
namespace {

using nlohmann::json;

std::string code_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const EnvError& e) {
    return e.code;
  }
  return "no error";
}

StepResult sample_result() {
  StepResult r;
  for (int i = 0; i < kStateDim; ++i) r.state[i] = 0.1 * i + 1.0 / 3.0;
  r.terms = RewardTerms{-4.0, 0.123456789, -2.5, -200.0, -0.0075};
  r.reward = r.terms.total();
  r.cost = 1.0;
  r.ttc_leader_s = 2.1;
  r.ttc_follower_s = std::numeric_limits<double>::infinity();
  r.terminated = true;
  r.truncated = false;
  r.lane_change_allowed = false;
  r.collided = true;
  r.lane_change_executed = true;
  r.lane_change_commanded = 1;
  r.accel_commanded_mps2 = 7.0;
  r.accel_executed_mps2 = 5.0;
  r.ego_lane = 1;
  r.ego_pos_m = 123.4;
  r.ego_speed_mps = 9.1;
  r.sim_time_s = 12.3;
  r.episode_step = 41;
  return r;
}

TEST(Codec, StepResultRoundTripsExactly) {
  const StepResult in = sample_result();
  const json j = json::parse(step_result_to_json(in, "step").dump());
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["type"], "step");
  EXPECT_TRUE(j["ttc_follower_s"].is_null());
  EXPECT_DOUBLE_EQ(j["ttc_leader_s"].get<double>(), 2.1);
  const StepResult out = step_result_from_json(j);
  EXPECT_EQ(out.state, in.state);
  EXPECT_EQ(out.reward, in.reward);
  EXPECT_EQ(out.terms.r_lc, in.terms.r_lc);
  EXPECT_EQ(out.terms.r_spd, in.terms.r_spd);
  EXPECT_EQ(out.terms.r_dis, in.terms.r_dis);
  EXPECT_EQ(out.terms.r_collision, in.terms.r_collision);
  EXPECT_EQ(out.terms.r_jerk, in.terms.r_jerk);
  EXPECT_EQ(out.cost, 1.0);
  EXPECT_EQ(out.ttc_leader_s, 2.1);
  EXPECT_TRUE(std::isinf(out.ttc_follower_s) && out.ttc_follower_s > 0);
  EXPECT_TRUE(out.terminated);
  EXPECT_FALSE(out.truncated);
  EXPECT_FALSE(out.lane_change_allowed);
  EXPECT_TRUE(out.collided);
  EXPECT_TRUE(out.lane_change_executed);
  EXPECT_EQ(out.lane_change_commanded, 1);
  EXPECT_EQ(out.accel_commanded_mps2, 7.0);
  EXPECT_EQ(out.accel_executed_mps2, 5.0);
  EXPECT_EQ(out.ego_lane, 1);
  EXPECT_EQ(out.ego_pos_m, 123.4);
  EXPECT_EQ(out.ego_speed_mps, 9.1);
  EXPECT_EQ(out.sim_time_s, 12.3);
  EXPECT_EQ(out.episode_step, 41);
}

TEST(Codec, StepResultRejectsMissingOrIllTypedFields) {
  json j = step_result_to_json(sample_result(), "step");
  j.erase("cost");
  EXPECT_EQ(code_of([&] { step_result_from_json(j); }), "bad_reply");
  j = step_result_to_json(sample_result(), "step");
  j["state"].erase(3);
  EXPECT_EQ(code_of([&] { step_result_from_json(j); }), "bad_reply");
  j = step_result_to_json(sample_result(), "step");
  j["info"]["ego_lane"] = "left";
  EXPECT_EQ(code_of([&] { step_result_from_json(j); }), "bad_reply");
}

TEST(Codec, ResetParamsRoundTrip) {
  ResetParams in;
  in.seed = 18446744073709551615ull;
  in.density_veh_per_km = 18.0;
  in.density_per_lane = false;
  in.ego_driver = EgoDriver::kSumo;
  in.time_limit_s = 55.5;
  in.ego_lane_change_mode = 512;
  const ResetParams out = reset_params_from_request(json::parse(reset_request(in).dump()));
  EXPECT_EQ(out.seed, in.seed);
  EXPECT_EQ(out.density_veh_per_km, 18.0);
  EXPECT_FALSE(out.density_per_lane);
  EXPECT_EQ(out.ego_driver, EgoDriver::kSumo);
  EXPECT_EQ(out.time_limit_s, 55.5);
  EXPECT_EQ(out.ego_lane_change_mode, 512);
  EXPECT_EQ(reset_request(ResetParams{}).at("ego_lane_change_mode"), 0);
}

TEST(Codec, AccelLagAndJerkWeightRoundTripAndDefault) {
  ResetParams in;
  in.accel_lag_alpha = 0.1;
  in.jerk_weight = 0.05;
  const ResetParams out = reset_params_from_request(json::parse(reset_request(in).dump()));
  EXPECT_EQ(out.accel_lag_alpha, 0.1);
  EXPECT_EQ(out.jerk_weight, 0.05);
  EXPECT_EQ(reset_request(ResetParams{}).at("accel_lag_alpha"), 1.0);
  EXPECT_EQ(reset_request(ResetParams{}).at("jerk_weight"), 0.005);
  const ResetParams absent = reset_params_from_request(json{{"type", "reset"}});
  EXPECT_EQ(absent.accel_lag_alpha, 1.0);
  EXPECT_EQ(absent.jerk_weight, 0.005);
  // Integers are numbers too; the edges of the ranges are accepted.
  const ResetParams edges = reset_params_from_request(parse_payload(R"({"accel_lag_alpha": 1, "jerk_weight": 0})"));
  EXPECT_EQ(edges.accel_lag_alpha, 1.0);
  EXPECT_EQ(edges.jerk_weight, 0.0);
  EXPECT_EQ(reset_params_from_request(parse_payload(R"({"accel_lag_alpha": 5e-324})")).accel_lag_alpha, 5e-324);
}

TEST(Codec, ResetOptionsOutOfRangeAreBadRequestsNamingFieldValueAndRange) {
  struct Case {
    const char* field;  // reset field
    const char* value;  // JSON text of the value
    const char* got;    // how the message quotes it
    const char* range;  // the accepted range as the message states it
  };
  std::vector<Case> cases = {
      {"accel_lag_alpha", "0", "(got 0)", "(0, 1]"},         {"accel_lag_alpha", "-0.5", "(got -0.5)", "(0, 1]"},
      {"accel_lag_alpha", "1.5", "(got 1.5)", "(0, 1]"},     {"accel_lag_alpha", "NaN", "(got \"NaN\")", "(0, 1]"},
      {"accel_lag_alpha", "Infinity", "(got \"Infinity\")", "(0, 1]"},
      {"accel_lag_alpha", "1e999", "(got", "(0, 1]"},        {"accel_lag_alpha", "\"0.5\"", "(got \"0.5\")", "(0, 1]"},
      {"accel_lag_alpha", "true", "(got true)", "(0, 1]"},   {"accel_lag_alpha", "null", "(got null)", "(0, 1]"},
      {"jerk_weight", "-0.005", "(got -0.005)", ">= 0"},     {"jerk_weight", "-Infinity", "(got \"-Infinity\")", ">= 0"},
      {"jerk_weight", "NaN", "(got \"NaN\")", ">= 0"},     {"jerk_weight", "[0.005]", "(got [0.005])", ">= 0"},
      {"jerk_weight", "false", "(got false)", ">= 0"},
  };
  for (const char* value : {"-1", "4096", "18446744073709551615", "512.0", "1.5", "NaN", "Infinity", "1e999",
                            "\"512\"", "true", "null", "[512]"})
    cases.push_back({"ego_lane_change_mode", value, "(got ", "[0, 4095]"});
  for (const Case& c : cases) {
    const std::string text = std::string(R"({")") + c.field + R"(": )" + c.value + "}";
    try {
      reset_params_from_request(parse_payload(text));
      ADD_FAILURE() << text << " accepted";
    } catch (const EnvError& e) {
      const std::string m = e.what();
      EXPECT_EQ(e.code, "bad_request") << text;
      EXPECT_NE(m.find(std::string("'") + c.field + "'"), std::string::npos) << m;
      EXPECT_NE(m.find(c.range), std::string::npos) << m;
      EXPECT_NE(m.find(c.got), std::string::npos) << m;
    }
  }
}

TEST(Codec, ResetParamsDefaultsWhenAbsent) {
  const ResetParams out = reset_params_from_request(json{{"type", "reset"}});
  EXPECT_EQ(out.seed, 0u);
  EXPECT_EQ(out.density_veh_per_km, 15.0);
  EXPECT_TRUE(out.density_per_lane);
  EXPECT_EQ(out.ego_driver, EgoDriver::kAgent);
  EXPECT_EQ(out.time_limit_s, 200.0);
  EXPECT_EQ(out.ego_lane_change_mode, 0);
}

TEST(Codec, ResetParamsBadFields) {
  EXPECT_EQ(code_of([] { reset_params_from_request(json{{"seed", -1}}); }), "bad_request");
  EXPECT_EQ(code_of([] { reset_params_from_request(json{{"seed", 1.5}}); }), "bad_request");
  EXPECT_EQ(code_of([] { reset_params_from_request(json{{"seed", "7"}}); }), "bad_request");
  EXPECT_EQ(code_of([] { reset_params_from_request(json{{"density_veh_per_km", "high"}}); }), "bad_request");
  EXPECT_EQ(code_of([] { reset_params_from_request(json{{"density_veh_per_km", -3}}); }), "bad_request");
  EXPECT_EQ(code_of([] { reset_params_from_request(json{{"density_per_lane", 1}}); }), "bad_request");
  EXPECT_EQ(code_of([] { reset_params_from_request(json{{"ego_driver", "human"}}); }), "bad_request");
  EXPECT_EQ(code_of([] { reset_params_from_request(json{{"time_limit_s", 0}}); }), "bad_request");
  EXPECT_EQ(code_of([] { reset_params_from_request(parse_payload(R"({"time_limit_s": NaN})")); }), "bad_request");
}

TEST(Codec, EgoLaneChangeModeIsAnIntegerIn0To4095) {
  for (const char* text : {R"({"ego_lane_change_mode": 0})", R"({"ego_lane_change_mode": 512})",
                           R"({"ego_lane_change_mode": 4095})"})
    EXPECT_EQ(reset_params_from_request(parse_payload(text)).ego_lane_change_mode,
              parse_payload(text).at("ego_lane_change_mode").get<int>());
  // Bad values: Codec.ResetOptionsOutOfRangeAreBadRequestsNamingFieldValueAndRange above.
}

TEST(Codec, StepRequestTextRoundTrips) {
  for (double a : {0.0, 1.5, -9.8, 5.0, 1.0 / 3.0, 1e-300, -123456.789}) {
    std::string text;
    write_step_request(text, Action{a, 1});
    const json j = parse_payload(text);
    EXPECT_EQ(j["type"], "step");
    const Action out = action_from_request(j, false);
    EXPECT_EQ(out.accel_mps2, a) << text;
    EXPECT_EQ(out.lane_change, 1);
  }
  const Action from_tree = action_from_request(step_request(Action{2.25, 0}), false);
  EXPECT_EQ(from_tree.accel_mps2, 2.25);
  EXPECT_EQ(from_tree.lane_change, 0);
}

TEST(Codec, NonFiniteAccelIsNonFiniteAction) {
  for (double a : {std::nan(""), std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
    std::string text;
    write_step_request(text, Action{a, 0});
    EXPECT_EQ(code_of([&] { action_from_request(parse_payload(text), false); }), "non_finite_action") << text;
  }
  EXPECT_EQ(code_of([] { action_from_request(parse_payload(R"({"type":"step","accel":1e999,"lane_change":0})"), false); }),
            "non_finite_action");
  EXPECT_EQ(code_of([] { action_from_request(parse_payload(R"({"type":"step","accel":"NaN","lane_change":0})"), false); }),
            "non_finite_action");
}

TEST(Codec, StepRequestBadFields) {
  EXPECT_EQ(code_of([] { action_from_request(json{{"accel", "fast"}, {"lane_change", 0}}, false); }), "bad_request");
  EXPECT_EQ(code_of([] { action_from_request(json{{"accel", 1.0}, {"lane_change", 2}}, false); }), "bad_request");
  EXPECT_EQ(code_of([] { action_from_request(json{{"accel", 1.0}, {"lane_change", 0.5}}, false); }), "bad_request");
  EXPECT_EQ(code_of([] { action_from_request(json{{"accel", 1.0}, {"lane_change", true}}, false); }), "bad_request");
  EXPECT_EQ(code_of([] { action_from_request(json{{"lane_change", 0}}, false); }), "bad_request");
  EXPECT_EQ(code_of([] { action_from_request(json{{"accel", 1.0}}, false); }), "bad_request");
  const Action sumo_driven = action_from_request(json{{"type", "step"}}, true);
  EXPECT_EQ(sumo_driven.accel_mps2, 0.0);
  EXPECT_EQ(sumo_driven.lane_change, 0);
}

TEST(Codec, EnvSpecRoundTripsWithConstants) {
  EnvSpec in;
  in.sumo_version = "SUMO v1_15_0+dfsg";
  in.bridge_version = "0.1.0";
  in.sublane = true;
  in.road_length_m = 1000.0;
  in.missing_gap_m = 150.0;
  const json j = json::parse(env_spec_to_json(in).dump());
  EXPECT_EQ(j["state_names"].size(), 10u);
  EXPECT_EQ(j["state_names"][0], "v_F1");
  EXPECT_EQ(j["state_units"][9], "m/s^2");
  EXPECT_EQ(j["state_high"][1].get<double>(), 150.0);
  EXPECT_EQ(j["state_high"][0].get<double>(), 16.67);
  EXPECT_EQ(j["state_low"][9].get<double>(), -9.8);
  EXPECT_EQ(j["reward_terms"][3], "r_collision");
  const EnvSpec out = env_spec_from_json(j);
  EXPECT_EQ(out.sumo_version, in.sumo_version);
  EXPECT_EQ(out.bridge_version, in.bridge_version);
  EXPECT_TRUE(out.sublane);
  EXPECT_EQ(out.missing_gap_m, 150.0);
  EXPECT_EQ(out.protocol, 1);
  EXPECT_EQ(out.accel_low_mps2, -9.8);
  EXPECT_EQ(out.accel_high_mps2, 5.0);
  EXPECT_EQ(out.step_length_s, 0.1);
  EXPECT_EQ(out.decision_period_steps, 10);
  EXPECT_EQ(out.lane_change_actions, 2);
  EXPECT_EQ(out.ttc_threshold_s, 2.7);
  EXPECT_EQ(out.lanes, 2);
}

TEST(Codec, EnvSpecWithOtherStateLayoutIsRejected) {
  json j = env_spec_to_json(EnvSpec{});
  j["state_names"][2] = "v_R2";
  EXPECT_EQ(code_of([&] { env_spec_from_json(j); }), "bad_reply");
  j = env_spec_to_json(EnvSpec{});
  j["state_names"].erase(9);
  EXPECT_EQ(code_of([&] { env_spec_from_json(j); }), "bad_reply");
}

TEST(Codec, ErrorReplyRaisesItsCode) {
  const json reply = json::parse(error_reply("not_reset", "step before reset").dump());
  try {
    throw_if_error_reply(reply);
    FAIL() << "no throw";
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "not_reset");
    EXPECT_STREQ(e.what(), "step before reset");
  }
  EXPECT_NO_THROW(throw_if_error_reply(json{{"status", "ok"}}));
  EXPECT_EQ(code_of([] { throw_if_error_reply(json{{"status", 1}}); }), "bad_reply");
  EXPECT_EQ(code_of([] { throw_if_error_reply(json::object()); }), "bad_reply");
}

TEST(Codec, PeerSentClientSideCodesAreBadReplies) {
  // `connection` and `bad_reply` are raised by clients only; from a bridge they are a protocol violation, so the
  // caller must not take an open connection for a lost one.
  for (const char* code : {"connection", "bad_reply"}) {
    try {
      throw_if_error_reply(error_reply(code, "bridge says so"));
      FAIL() << "no throw for " << code;
    } catch (const EnvError& e) {
      EXPECT_EQ(e.code, "bad_reply") << code;
      EXPECT_NE(std::string(e.what()).find(code), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bridge says so"), std::string::npos) << e.what();
    }
  }
}

TEST(Codec, ParsePayloadRejectsNonObjectsAndGarbage) {
  EXPECT_EQ(code_of([] { parse_payload("{\"type\": "); }), "bad_json");
  EXPECT_EQ(code_of([] { parse_payload("[1,2]"); }), "bad_json");
  EXPECT_EQ(code_of([] { parse_payload("42"); }), "bad_json");
  EXPECT_EQ(code_of([] { parse_payload(std::string("\xff\xfe\x00\x01", 4)); }), "bad_json");
  EXPECT_EQ(code_of([] { parse_payload("{NaNa: 1}"); }), "bad_json");
}

TEST(Codec, ErrorReplyTextSurvivesInvalidUtf8) {
  const std::string text = error_reply_text("bad_json", std::string("last read: '\xff\xc3'"));
  const json j = json::parse(text);
  EXPECT_EQ(j["code"], "bad_json");
  EXPECT_EQ(j["status"], "error");
}

TEST(Codec, ParsePayloadKeepsStringsThatLookNonFinite) {
  const json j = parse_payload(R"({"client":"NaN Infinity 1e999 \"x\"","v":NaN,"w":-1e400,"z":2.5})");
  EXPECT_EQ(j["client"], "NaN Infinity 1e999 \"x\"");
  EXPECT_EQ(j["v"], "NaN");
  EXPECT_EQ(j["w"], "-Infinity");
  EXPECT_EQ(j["z"].get<double>(), 2.5);
}

}  // namespace
}  // namespace lc
