// agent probe's pure parts: trace reading (written by the trace writer itself), the sweep grid, and the probed
// actions of a tiny linear policy whose outputs are known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "driving/longitudinal_shield.hpp"
#include "policy_probe.hpp"
#include "run/run_files.hpp"
#include "step_csv.hpp"
#include "temp_config_file.hpp"

namespace lc::app {
namespace {

constexpr double kMuPerGap = 0.01;        // the linear actor's mean of u per metre of d_F0
constexpr double kLogitPerRearGap = 0.1;  // its change-minus-keep logit per metre of d_R1
constexpr double kLogStd = -1.0;          // its log-std head

// A one-layer actor over the raw state: mu = 0.01 d_F0, log-std -1, logit(change) - logit(keep) = 0.1 d_R1.
agent::Policy linear_policy(agent::DrivingSettings driving = {}) {
  agent::nn::Mlp<float> actor({kStateDim, 4});
  actor.weight(0)(0, kDF0) = static_cast<float>(kMuPerGap);
  actor.bias(0)(1) = static_cast<float>(kLogStd);
  actor.weight(0)(3, kDR1) = static_cast<float>(kLogitPerRearGap);
  agent::HeadConstants heads;
  heads.actor_sees_accel = true;
  return agent::Policy(actor, agent::ObsNormalizer(std::vector<double>(kStateDim, -1.0), std::vector<double>(kStateDim, 1.0), false),
                       heads, driving);
}

double expected_accel(double d_f0) { return -2.4 + 7.4 * std::tanh(kMuPerGap * d_f0); }
double expected_p_change(double d_r1) { return 1.0 / (1.0 + std::exp(-kLogitPerRearGap * d_r1)); }

StepResult observation(int step, double d_f0, double d_r1, bool allowed) {
  StepResult r;
  for (int i = 0; i < kStateDim; ++i) r.state[static_cast<std::size_t>(i)] = 10.0 + i + 0.125 * step;
  r.state[kDF0] = d_f0;
  r.state[kDR1] = d_r1;
  r.state[kAEgo] = 0.0;
  r.episode_step = step;
  r.lane_change_allowed = allowed;
  return r;
}

// A trace of two episodes, three observations each, written by the evaluation's own row writer.
std::string two_episode_trace() {
  std::string text = step_csv_header() + "\n";
  for (int episode = 0; episode < 2; ++episode)
    for (int step = 0; step < 3; ++step) {
      const Action sent{step == 0 ? 0.0 : -1.0 / 3.0 * step - episode, step == 2 ? 1 : 0};
      text += step_csv_row(episode, 7, sent, observation(step, 40.0 + step + 0.1 * episode, -2.0 + step, step % 2 == 0)) +
              "\n";
    }
  return text;
}

TEST(PolicyProbe, ReadsOneEpisodeWithTheActionSentFromEachObservation) {
  const auto path = write_temp("probe_trace.csv", two_episode_trace());
  const auto episode = read_trace_episode(path, 1);
  ASSERT_EQ(episode.size(), 3U);
  for (int step = 0; step < 3; ++step) {
    const auto& o = episode[static_cast<std::size_t>(step)];
    EXPECT_EQ(o.episode, 1);
    EXPECT_EQ(o.step, step);
    EXPECT_EQ(o.state, observation(step, 40.0 + step + 0.1, -2.0 + step, false).state);  // exact round trip
    EXPECT_EQ(o.lane_change_allowed, step % 2 == 0);
  }
  // The action in a row was sent from the observation before it: step k's traced action is row k + 1's.
  EXPECT_EQ(episode[0].traced_accel_mps2, -1.0 / 3.0 - 1.0);
  EXPECT_EQ(episode[0].traced_lane_change, 0);
  EXPECT_EQ(episode[1].traced_accel_mps2, -2.0 / 3.0 - 1.0);
  EXPECT_EQ(episode[1].traced_lane_change, 1);
  EXPECT_TRUE(std::isnan(episode[2].traced_accel_mps2));
  EXPECT_EQ(episode[2].traced_lane_change, -1);
  // Every episode at once, each with its own last row.
  const auto all = read_trace(path);
  ASSERT_EQ(all.size(), 2U);
  EXPECT_EQ(all.at(0).size(), 3U);
  EXPECT_EQ(all.at(0)[1].traced_accel_mps2, -2.0 / 3.0);
  EXPECT_EQ(all.at(0)[2].traced_lane_change, -1);
  EXPECT_EQ(all.at(1)[0].state, episode[0].state);
}

// The message of the std::exception f throws ("" when it throws none).
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(PolicyProbe, BadTracesAreNamed) {
  const std::string good = two_episode_trace();
  const auto path = write_temp("probe_bad.csv", good);
  EXPECT_NE(error_of([&] { read_trace_episode(path, 5); }).find("no rows of episode 5 (it holds episodes 0 1)"),
            std::string::npos);
  EXPECT_NE(error_of([&] { read_trace_episode(path + ".missing", 0); }).find("cannot open"), std::string::npos);

  std::string cut = good.substr(0, good.size() - 30) + "\n";  // the last row loses its last fields
  EXPECT_NE(error_of([&] { read_trace_episode(write_temp("probe_cut.csv", cut), 1); }).find("line 7"), std::string::npos);

  // Episode 0, step 1 (line 3) with d_F0 = nan.
  std::istringstream in(good);
  std::string nan_gap, line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    if (line_no == 3) {
      auto fields = split_csv_line(line);
      fields[4 + kDF0] = "nan";  // after episode, seed, step, sim_time_s
      line.clear();
      for (std::size_t k = 0; k < fields.size(); ++k) line += (k ? "," : "") + fields[k];
    }
    nan_gap += line + "\n";
  }
  const std::string msg = error_of([&] { read_trace_episode(write_temp("probe_nan.csv", nan_gap), 0); });
  EXPECT_NE(msg.find("line 3 d_F0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a finite number"), std::string::npos) << msg;

  const std::string no_column = "episode,step\n0,0\n";
  EXPECT_NE(error_of([&] { read_trace_episode(write_temp("probe_cols.csv", no_column), 0); }).find("no column"),
            std::string::npos);
}

TEST(PolicyProbe, SweepGridsAndOverrides) {
  const StateSweep s = parse_state_sweep("d_F0=5:80:16");
  EXPECT_EQ(s.index, kDF0);
  ASSERT_EQ(s.values.size(), 16U);
  EXPECT_EQ(s.values.front(), 5.0);
  EXPECT_EQ(s.values.back(), 80.0);
  EXPECT_DOUBLE_EQ(s.values[1], 10.0);
  EXPECT_NE(error_of([] { parse_state_sweep("gap=1:2:3"); }).find("unknown state entry 'gap'"), std::string::npos);
  EXPECT_NE(error_of([] { parse_state_sweep("d_F0=1:2:1"); }).find("COUNT"), std::string::npos);
  EXPECT_NE(error_of([] { parse_state_sweep("d_F0=1:inf:4"); }).find("not a finite number"), std::string::npos);
  EXPECT_NE(error_of([] { parse_state_sweep("d_F0=1:2"); }).find("expected FROM:TO:COUNT"), std::string::npos);

  std::array<double, kStateDim> state{};
  apply_state_override(state, "a_ego=-1.5");
  EXPECT_EQ(state[kAEgo], -1.5);
  EXPECT_NE(error_of([&] { apply_state_override(state, "a_ego=fast"); }).find("not a finite number"), std::string::npos);
  EXPECT_NE(error_of([&] { apply_state_override(state, "a_ego"); }).find("NAME=VALUE"), std::string::npos);
}

TEST(PolicyProbe, KnownForwardOfALinearActor) {
  auto policy = linear_policy();
  for (double d_f0 : {-50.0, 0.0, 12.5, 80.0})
    for (double d_r1 : {-20.0, 0.0, 30.0}) {
      const auto r = policy.read(observation(0, d_f0, d_r1, true).state, true, 0);
      EXPECT_NEAR(r.deterministic.accel_mps2, expected_accel(d_f0), 1e-5);
      EXPECT_NEAR(r.accel_log_std, kLogStd, 1e-6);
      EXPECT_NEAR(r.p_change, expected_p_change(d_r1), 1e-6);
      EXPECT_EQ(r.deterministic.lane_change, d_r1 > 0 ? 1 : 0);  // argmax of the two logits
      // The lane change probability is the unmasked one; the action respects the mask.
      const auto masked = policy.read(observation(0, d_f0, d_r1, false).state, false, 0);
      EXPECT_EQ(masked.p_change, r.p_change);
      EXPECT_EQ(masked.deterministic.lane_change, 0);
    }
}

TEST(PolicyProbe, EpisodeReplayActsAsEvaluationDoes) {
  agent::DrivingSettings driving;
  driving.longitudinal_shield.enabled = true;  // the sent acceleration is the shielded one
  auto policy = linear_policy(driving);
  std::vector<TraceObservation> episode(3);
  for (int k = 0; k < 3; ++k) {
    episode[static_cast<std::size_t>(k)].step = k;
    episode[static_cast<std::size_t>(k)].state = observation(k, k == 1 ? 3.0 : 60.0, 5.0, true).state;
    episode[static_cast<std::size_t>(k)].state[kVF0] = 0.0;  // a stopped leader: the shield caps at 3 m
    episode[static_cast<std::size_t>(k)].lane_change_allowed = k != 1;
  }
  episode[0].traced_accel_mps2 = shielded_accel_mps2(episode[0].state, expected_accel(60.0), driving.longitudinal_shield,
                                                     driving.accel_lag_alpha);
  episode[0].traced_lane_change = 1;
  episode[1].traced_accel_mps2 = 0.5;
  episode[1].traced_lane_change = 1;
  const auto rows = probe_episode(policy, eval_shields(default_config("pasac_pidlag"), policy), episode);
  ASSERT_EQ(rows.size(), 2U);  // nothing was sent from the last observation
  EXPECT_EQ(rows[0].steps_to_decision, 0);
  EXPECT_EQ(rows[1].steps_to_decision, 9);
  EXPECT_LT(rows[1].accel_sent_mps2, rows[1].reading.deterministic.accel_mps2);  // the shield cut it
  EXPECT_EQ(rows[1].reading.deterministic.lane_change, 0);  // not a decision step
  const ReplayAgreement a = replay_agreement(rows);
  EXPECT_EQ(a.rows, 2);
  EXPECT_EQ(a.lane_change_matches, 1);
  EXPECT_EQ(a.large_cuts, 2);  // an ego at 18 m/s 60 m and 3 m behind a stopped leader
  EXPECT_NEAR(a.max_accel_diff_mps2, std::abs(0.5 - rows[1].accel_sent_mps2), 1e-12);
  EXPECT_GT(a.max_accel_diff_mps2, 1.0);
}

TEST(PolicyProbe, ShieldsAreThePolicysOwnOrTheEvaluationsForAPolicyWithout) {
  TrainConfig config = default_config("pasac_pidlag");
  config.shield.longitudinal.min_gap_m = 12.0;
  const auto bare = linear_policy();
  EXPECT_FALSE(eval_shields(config, bare).longitudinal.enabled);
  EXPECT_FALSE(eval_shields(config, bare).lane_change.enabled);
  config.eval.longitudinal_shield = EvalLongitudinalShield::kOn;
  config.eval.lane_change_shield = true;
  EXPECT_TRUE(eval_shields(config, bare).longitudinal.enabled);
  EXPECT_EQ(eval_shields(config, bare).longitudinal.min_gap_m, 12.0);
  EXPECT_TRUE(eval_shields(config, bare).lane_change.enabled);
  agent::DrivingSettings own;
  own.longitudinal_shield.enabled = true;
  own.longitudinal_shield.min_gap_m = 3.0;
  EXPECT_EQ(eval_shields(config, linear_policy(own)).longitudinal.min_gap_m, 3.0);  // its training shield stays
}

TEST(PolicyProbe, SweepsCoverEveryCombinationFirstOutermost) {
  auto policy = linear_policy();
  TraceObservation at;
  at.step = 13;
  at.state = observation(13, 40.0, 5.0, false).state;
  const std::vector<StateSweep> sweeps{parse_state_sweep("d_F0=0:20:3"), parse_state_sweep("d_R1=-5:5:2")};
  const auto rows = probe_sweeps(policy, PolicyShields{}, at, sweeps);
  ASSERT_EQ(rows.size(), 6U);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double d_f0 = 10.0 * static_cast<double>(i / 2), d_r1 = i % 2 == 0 ? -5.0 : 5.0;
    auto want = at.state;
    want[kDF0] = d_f0;
    want[kDR1] = d_r1;
    EXPECT_EQ(rows[i].state, want) << "row " << i;
    EXPECT_EQ(rows[i].step, 13);
    EXPECT_EQ(rows[i].steps_to_decision, 7);
    EXPECT_NEAR(rows[i].reading.deterministic.accel_mps2, expected_accel(d_f0), 1e-5);
    EXPECT_NEAR(rows[i].reading.p_change, expected_p_change(d_r1), 1e-6);
    EXPECT_EQ(rows[i].traced_lane_change, -1);
  }
  EXPECT_NE(error_of([&] { probe_sweeps(policy, PolicyShields{}, at, {sweeps[0], sweeps[0]}); }).find("d_F0 is swept twice"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              probe_sweeps(policy, PolicyShields{}, at, {parse_state_sweep("d_F0=0:1:2000"), parse_state_sweep("d_R1=0:1:2000")});
            }).find("combinations"),
            std::string::npos);
}

TEST(PolicyProbe, CsvRowsMatchTheHeader) {
  auto policy = linear_policy();
  TraceObservation at;
  at.state = observation(0, 40.0, 5.0, true).state;
  const auto rows = probe_sweeps(policy, PolicyShields{}, at, {parse_state_sweep("d_F0=0:20:3")});
  const auto header = split_csv_line(probe_csv_header());
  for (const auto& r : rows) {
    const auto f = split_csv_line(probe_csv_row(r));
    ASSERT_EQ(f.size(), header.size());
    EXPECT_EQ(std::stod(f[2 + kDF0]), r.state[kDF0]);  // after episode and step
    EXPECT_EQ(f.back(), "");  // no traced action
  }
}

}  // namespace
}  // namespace lc::app
