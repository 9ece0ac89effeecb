// The one-pass step reply writer/reader agrees with the JSON tree codec, and declines anything else.
#include <gtest/gtest.h>

#include <cmath>

#include "json_codec.hpp"
#include "step_reply_text.hpp"

namespace lc {
namespace {

using nlohmann::json;

StepResult varied_result(int k) {
  StepResult r;
  for (int i = 0; i < kStateDim; ++i) r.state[i] = std::sin(0.37 * (i + 1) * (k + 1)) * 100.0 + 1e-17 * k;
  r.terms = RewardTerms{k % 3 == 0 ? -4.0 : 0.0, 0.1 * std::cos(k), -1.0 / (k + 3), k % 7 == 0 ? -200.0 : 0.0,
                        -0.005 * k};
  r.reward = r.terms.total();
  r.cost = k % 2;
  r.ttc_leader_s = k % 4 == 0 ? std::numeric_limits<double>::infinity() : 1.0 / 3.0 + k;
  r.ttc_follower_s = k % 5 == 0 ? 2.0 : std::numeric_limits<double>::infinity();
  r.terminated = k % 7 == 0;
  r.truncated = k % 11 == 0;
  r.lane_change_allowed = k % 10 == 0;
  r.collided = k % 7 == 0;
  r.lane_change_executed = k % 13 == 0;
  r.lane_change_commanded = k % 2;
  r.accel_commanded_mps2 = -9.8 + 0.1 * k;
  r.accel_executed_mps2 = 5.0 - 0.3 * k;
  r.ego_lane = k % 2;
  r.ego_pos_m = 12.5 * k;
  r.ego_speed_mps = 0.01 * k;
  r.sim_time_s = 0.1 * k;
  r.episode_step = k;
  return r;
}

void expect_same(const StepResult& a, const StepResult& b) {
  EXPECT_EQ(a.state, b.state);
  EXPECT_EQ(a.reward, b.reward);
  EXPECT_EQ(a.terms.r_lc, b.terms.r_lc);
  EXPECT_EQ(a.terms.r_spd, b.terms.r_spd);
  EXPECT_EQ(a.terms.r_dis, b.terms.r_dis);
  EXPECT_EQ(a.terms.r_collision, b.terms.r_collision);
  EXPECT_EQ(a.terms.r_jerk, b.terms.r_jerk);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.ttc_leader_s, b.ttc_leader_s);
  EXPECT_EQ(a.ttc_follower_s, b.ttc_follower_s);
  EXPECT_EQ(a.terminated, b.terminated);
  EXPECT_EQ(a.truncated, b.truncated);
  EXPECT_EQ(a.lane_change_allowed, b.lane_change_allowed);
  EXPECT_EQ(a.collided, b.collided);
  EXPECT_EQ(a.lane_change_executed, b.lane_change_executed);
  EXPECT_EQ(a.lane_change_commanded, b.lane_change_commanded);
  EXPECT_EQ(a.accel_commanded_mps2, b.accel_commanded_mps2);
  EXPECT_EQ(a.accel_executed_mps2, b.accel_executed_mps2);
  EXPECT_EQ(a.ego_lane, b.ego_lane);
  EXPECT_EQ(a.ego_pos_m, b.ego_pos_m);
  EXPECT_EQ(a.ego_speed_mps, b.ego_speed_mps);
  EXPECT_EQ(a.sim_time_s, b.sim_time_s);
  EXPECT_EQ(a.episode_step, b.episode_step);
}

TEST(StepReplyText, WriterMatchesTheTreeEncoder) {
  for (int k = 0; k < 50; ++k) {
    const StepResult r = varied_result(k);
    std::string text;
    write_step_reply(text, r, "step");
    EXPECT_EQ(json::parse(text), step_result_to_json(r, "step")) << text;
  }
}

TEST(StepReplyText, ReaderMatchesTheTreeDecoderExactly) {
  for (int k = 0; k < 50; ++k) {
    const StepResult r = varied_result(k);
    const std::string text = step_result_to_json(r, "reset").dump();
    StepResult fast;
    ASSERT_TRUE(try_read_step_reply(text, fast)) << text;
    expect_same(fast, step_result_from_json(json::parse(text)));
    expect_same(fast, r);
  }
}

TEST(StepReplyText, ReaderIgnoresUnknownFieldsAndOrder) {
  json j = step_result_to_json(varied_result(3), "step");
  j["extra"] = json{{"nested", {1, 2, 3}}};
  j["info"]["future_field"] = "x";
  StepResult fast;
  ASSERT_TRUE(try_read_step_reply(j.dump(), fast));
  expect_same(fast, varied_result(3));
}

TEST(StepReplyText, ReaderDeclinesEverythingElse) {
  StepResult out;
  EXPECT_FALSE(try_read_step_reply(error_reply("not_reset", "x").dump(), out));
  EXPECT_FALSE(try_read_step_reply("not json", out));
  EXPECT_FALSE(try_read_step_reply("", out));
  const json good = step_result_to_json(varied_result(1), "step");
  for (const char* field : {"state", "reward", "cost", "ttc_leader_s", "terminated", "info", "reward_terms", "status"}) {
    json j = good;
    j.erase(field);
    EXPECT_FALSE(try_read_step_reply(j.dump(), out)) << "without " << field;
  }
  json j = good;
  j["info"].erase("episode_step");
  EXPECT_FALSE(try_read_step_reply(j.dump(), out));
  j = good;
  j["info"]["ego_lane"] = 1.5;
  EXPECT_FALSE(try_read_step_reply(j.dump(), out));
  j = good;
  j["state"].push_back(1.0);
  EXPECT_FALSE(try_read_step_reply(j.dump(), out));
  j = good;
  j["state"][4] = nullptr;
  EXPECT_FALSE(try_read_step_reply(j.dump(), out));
  j = good;
  j["terminated"] = 1;
  EXPECT_FALSE(try_read_step_reply(j.dump(), out));
  j = good;
  j["cost"] = true;
  EXPECT_FALSE(try_read_step_reply(j.dump(), out));
  j = good;
  j["reward_terms"]["r_lc"] = "big";
  EXPECT_FALSE(try_read_step_reply(j.dump(), out));
}

}  // namespace
}  // namespace lc
