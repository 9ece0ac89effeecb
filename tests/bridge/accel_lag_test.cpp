// ResetParams::accel_lag_alpha and ::jerk_weight reach the ego: the lag shapes the executed acceleration
// (reply and SUMO's speed agree), the jerk weight scales r_jerk, the defaults reproduce the episode without them.
#include <libsumo/libtraci.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <string>
#include <vector>

#include "json_codec.hpp"
#include "sumo_env_fixture.hpp"

namespace lc::test {
namespace {

class AccelLagTest : public SumoEnvTest {};

// A fixed mixed action sequence: accelerations in [-8, 8) m/s^2 (above 5 clipped), some lane changes.
std::vector<Action> mixed_actions(int n) {
  std::vector<Action> out;
  std::uint64_t x = 0x9E3779B97F4A7C15ULL;
  for (int k = 0; k < n; ++k) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    const double u = static_cast<double>(x >> 11) / 9007199254740992.0;  // [0, 1)
    out.push_back(Action{-8.0 + 16.0 * u, (x >> 3) % 5 == 0 ? kChangeLane : kKeepLane});
  }
  return out;
}

// Every reply of one episode (the reset's included) as the wire's JSON text.
std::vector<std::string> episode_replies(Environment& env, const ResetParams& p, const std::vector<Action>& actions) {
  std::vector<std::string> replies;
  StepResult r = env.reset(p);
  replies.push_back(dump_json(step_result_to_json(r, "reset")));
  for (const Action& a : actions) {
    if (r.terminated || r.truncated) break;
    r = env.step(a);
    replies.push_back(dump_json(step_result_to_json(r, "step")));
  }
  return replies;
}

TEST_F(AccelLagTest, AlphaPointOneRampsAConstantCommandGeometrically) {
  start();
  ResetParams p = params(3, 0.0);  // empty road: nothing but the command moves the ego
  p.accel_lag_alpha = 0.1;
  StepResult r = env->reset(p);
  double v = r.ego_speed_mps;
  double prev = 0.0;
  double max_dev = 0.0;  // largest |executed - 3 (1 - 0.9^k)|, m/s^2
  std::printf("executed:");
  for (int k = 1; k <= 20; ++k) {
    r = env->step(Action{3.0, kKeepLane});
    const double expected = 3.0 * (1.0 - std::pow(0.9, k));  // 0.3, 0.57, 0.813, ...
    const double sumo_v = libtraci::Vehicle::getSpeed("ego");
    if (k <= 4) std::printf(" %.6f", r.accel_executed_mps2);
    max_dev = std::max(max_dev, std::abs(r.accel_executed_mps2 - expected));
    EXPECT_NEAR(r.accel_executed_mps2, expected, 1e-6) << "step " << k;
    EXPECT_NEAR(sumo_v - v, 0.1 * expected, 1e-6) << "step " << k << ": SUMO's speed change";
    EXPECT_EQ(r.ego_speed_mps, sumo_v);
    EXPECT_EQ(r.state[kAEgo], r.accel_executed_mps2) << "a_ego is the executed acceleration";
    EXPECT_EQ(r.accel_commanded_mps2, 3.0) << "the command is reported as received";
    EXPECT_NEAR(r.terms.r_jerk, -0.005 * std::abs(r.accel_executed_mps2 - prev), 1e-12) << "r_jerk sees the lag";
    prev = r.accel_executed_mps2;
    v = sumo_v;
  }
  std::printf(" ... %.6f after 20 steps (largest deviation from 3 (1 - 0.9^k): %.3g m/s^2)\n",
              r.accel_executed_mps2, max_dev);
  EXPECT_NEAR(r.accel_executed_mps2, 3.0 * (1.0 - std::pow(0.9, 20)), 1e-6);

  // A clipped command is lagged after clipping: from a ~ 2.636, +12 m/s^2 (clipped to 5) steps by 0.1 (5 - a).
  const double a_before = r.accel_executed_mps2;
  r = env->step(Action{12.0, kKeepLane});
  EXPECT_NEAR(r.accel_executed_mps2, a_before + 0.1 * (5.0 - a_before), 1e-6);
  // A new reset starts the lag from 0 again.
  r = env->reset(p);
  EXPECT_EQ(r.accel_executed_mps2, 0.0);
  r = env->step(Action{-5.0, kKeepLane});
  EXPECT_NEAR(r.accel_executed_mps2, -0.5, 1e-6);
}

TEST_F(AccelLagTest, LagStopsAtZeroSpeedAndRestartsFromWhatWasExecuted) {
  start();
  ResetParams p = params(3, 0.0);
  p.accel_lag_alpha = 0.5;
  StepResult r = env->reset(p);
  // Brake hard until the ego stands: on the last braking step the executed acceleration is what SUMO
  // realised (-v / 0.1), less than the lagged command, and that is what the reply reports.
  int steps = 0;
  double v_before = r.ego_speed_mps, lagged = 0.0;
  while (r.ego_speed_mps > 0.0 && steps < 100) {
    v_before = r.ego_speed_mps;
    lagged = r.accel_executed_mps2 + 0.5 * (-9.8 - r.accel_executed_mps2);
    r = env->step(Action{-9.8, kKeepLane});
    ++steps;
  }
  ASSERT_EQ(r.ego_speed_mps, 0.0) << "the ego did not stop in 100 steps";
  const double at_stop = r.accel_executed_mps2;
  EXPECT_NEAR(at_stop, -v_before / kStepLengthS, 1e-6);
  EXPECT_GT(at_stop, lagged + 1e-3) << "the speed reached 0 before the lagged command was used up";
  EXPECT_EQ(r.state[kAEgo], at_stop);
  r = env->step(Action{-9.8, kKeepLane});
  EXPECT_NEAR(r.accel_executed_mps2, 0.0, 1e-9) << "standing still: nothing is executed";
  r = env->step(Action{2.0, kKeepLane});
  EXPECT_NEAR(r.accel_executed_mps2, 1.0, 1e-6) << "the lag restarts from the executed 0, not from -9.8";
  std::printf("stopped after %d steps: last braking step executed %.4f m/s^2 (lagged command %.4f)\n", steps,
              at_stop, lagged);
}

TEST_F(AccelLagTest, DefaultsReproduceTheEpisodeWithoutTheFieldsExactly) {
  start();
  const std::vector<Action> actions = mixed_actions(400);
  // Field absent (as an older client sends it) and given explicitly with the defaults, through the codec.
  const ResetParams absent = reset_params_from_request(parse_payload(R"({"seed": 11, "density_veh_per_km": 15})"));
  const ResetParams explicit_defaults = reset_params_from_request(
      parse_payload(R"({"seed": 11, "density_veh_per_km": 15, "accel_lag_alpha": 1, "jerk_weight": 0.005})"));
  const std::vector<std::string> a = episode_replies(*env, absent, actions);
  const std::vector<std::string> b = episode_replies(*env, explicit_defaults, actions);
  ASSERT_GT(a.size(), 50u);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k], b[k]) << "reply " << k;

  // Without a lag the executed acceleration is the clipped command (today's behaviour) while the speed is > 0.
  StepResult r = env->reset(absent);
  int checked = 0;
  for (const Action& act : actions) {
    if (r.terminated || r.truncated) break;
    const double v = r.ego_speed_mps;
    r = env->step(act);
    const double clipped = std::clamp(act.accel_mps2, kAccelMinMps2, kAccelMaxMps2);
    if (v + clipped * kStepLengthS > 0.0) {
      EXPECT_NEAR(r.accel_executed_mps2, clipped, 1e-6) << "step " << r.episode_step;
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);

  // A lag changes the episode (so the comparison above would see a field that is not honoured).
  ResetParams lagged = absent;
  lagged.accel_lag_alpha = 0.5;
  const std::vector<std::string> c = episode_replies(*env, lagged, actions);
  EXPECT_NE(c.size() > 1 ? c[1] : "", a[1]) << "alpha 0.5 gave the same first step as no lag";
  std::printf("%zu replies identical with the fields absent and with the defaults given\n", a.size());
}

TEST_F(AccelLagTest, JerkWeightScalesRJerkAndNothingElse) {
  start();
  const std::vector<Action> actions = mixed_actions(300);
  ResetParams paper = params(12, 15.0);
  ResetParams heavy = paper;
  heavy.jerk_weight = 0.05;
  StepResult rp = env->reset(paper);
  std::vector<StepResult> paper_steps;
  for (const Action& a : actions) {
    if (rp.terminated || rp.truncated) break;
    rp = env->step(a);
    paper_steps.push_back(rp);
  }
  ASSERT_GT(paper_steps.size(), 50u);
  StepResult rh = env->reset(heavy);
  int nonzero = 0;
  double sum_paper = 0.0, sum_heavy = 0.0;
  for (std::size_t k = 0; k < paper_steps.size(); ++k) {
    rh = env->step(actions[k]);
    const StepResult& q = paper_steps[k];
    for (int i = 0; i < kStateDim; ++i) ASSERT_EQ(rh.state[i], q.state[i]) << kStateNames[i] << " at step " << k;
    EXPECT_EQ(rh.accel_executed_mps2, q.accel_executed_mps2);
    EXPECT_EQ(rh.terms.r_spd, q.terms.r_spd);
    EXPECT_EQ(rh.terms.r_dis, q.terms.r_dis);
    EXPECT_EQ(rh.terms.r_lc, q.terms.r_lc);
    EXPECT_EQ(rh.terms.r_collision, q.terms.r_collision);
    EXPECT_EQ(rh.cost, q.cost);
    EXPECT_NEAR(rh.terms.r_jerk, 10.0 * q.terms.r_jerk, 1e-12 * (1.0 + std::abs(q.terms.r_jerk))) << "step " << k;
    EXPECT_NEAR(rh.reward - q.reward, rh.terms.r_jerk - q.terms.r_jerk, 1e-9);
    if (q.terms.r_jerk != 0.0) ++nonzero;
    sum_paper += q.terms.r_jerk;
    sum_heavy += rh.terms.r_jerk;
  }
  EXPECT_GT(nonzero, 50);
  std::printf("%zu steps: sum r_jerk %.6f (0.005) vs %.6f (0.05), ratio %.12f\n", paper_steps.size(), sum_paper,
              sum_heavy, sum_heavy / sum_paper);
  // jerk_weight 0 removes the term.
  ResetParams none = paper;
  none.jerk_weight = 0.0;
  StepResult r0 = env->reset(none);
  for (std::size_t k = 0; k < 20; ++k) {
    r0 = env->step(actions[k]);
    EXPECT_EQ(r0.terms.r_jerk, 0.0);
  }
}

TEST_F(AccelLagTest, SumoDriverIgnoresTheLag) {
  start();
  ResetParams p = params(5, 15.0, EgoDriver::kSumo);
  const std::vector<Action> idle(150, Action{});
  const std::vector<std::string> plain = episode_replies(*env, p, idle);
  p.accel_lag_alpha = 0.1;
  const std::vector<std::string> lagged = episode_replies(*env, p, idle);
  ASSERT_EQ(plain.size(), lagged.size());
  for (std::size_t k = 0; k < plain.size(); ++k) ASSERT_EQ(plain[k], lagged[k]) << "reply " << k;
}

TEST_F(AccelLagTest, BadAlphaAndJerkWeightAreRefusedBeforeSumo) {
  start();
  struct Bad {
    double alpha;        // accel_lag_alpha
    double jerk_weight;  // jerk_weight
    const char* needle;  // what the message must contain
  };
  const double inf = std::numeric_limits<double>::infinity();
  for (const Bad& b : {Bad{0.0, 0.005, "accel_lag_alpha 0 "}, Bad{1.5, 0.005, "accel_lag_alpha 1.5 "},
                       Bad{std::nan(""), 0.005, "accel_lag_alpha nan"}, Bad{1.0, -0.1, "jerk_weight -0.1 "},
                       Bad{1.0, inf, "jerk_weight inf"}}) {
    ResetParams p = params(4, 0.0);
    p.accel_lag_alpha = b.alpha;
    p.jerk_weight = b.jerk_weight;
    try {
      env->reset(p);
      ADD_FAILURE() << b.needle << " accepted";
    } catch (const EnvError& e) {
      EXPECT_EQ(e.code, "bad_request");
      EXPECT_NE(std::string(e.what()).find(b.needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("outside the accepted range"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(env->reset(params(4, 0.0)));  // the environment still serves
  EXPECT_NO_THROW(env->step(Action{1.0, kKeepLane}));
}

}  // namespace
}  // namespace lc::test
