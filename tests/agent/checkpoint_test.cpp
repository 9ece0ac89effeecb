// Checkpoints: round trip, refusal of corrupt / truncated / mismatched files, resume == straight run (PIDLag and
// Lag), files of every earlier version, exported policy.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "agent_fixture.hpp"

namespace lc::agent {
namespace {

using test::feed;
using test::temp_path;
using test::tiny_agent_config;

std::unique_ptr<PasacAgent> make_agent(Algorithm algorithm) {
  return std::make_unique<PasacAgent>(tiny_agent_config(algorithm), test::state_low(), test::state_high());
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Every piece of learner state, bit for bit.
void expect_same_state(const PasacAgent& a, const PasacAgent& b) {
  const auto& x = a.learner();
  const auto& y = b.learner();
  EXPECT_TRUE(x.actor.params() == y.actor.params());
  EXPECT_TRUE(x.q1.params() == y.q1.params());
  EXPECT_TRUE(x.q2.params() == y.q2.params());
  EXPECT_TRUE(x.qc.params() == y.qc.params());
  EXPECT_TRUE(x.q1_target.params() == y.q1_target.params());
  EXPECT_TRUE(x.qc_target.params() == y.qc_target.params());
  EXPECT_TRUE(x.actor_opt.first_moment() == y.actor_opt.first_moment());
  EXPECT_TRUE(x.q2_opt.second_moment() == y.q2_opt.second_moment());
  EXPECT_EQ(x.actor_opt.step_count(), y.actor_opt.step_count());
  EXPECT_EQ(a.lambda(), b.lambda());
  EXPECT_EQ(a.pid().state().integral, b.pid().state().integral);
  EXPECT_EQ(a.pid().state().previous_jc, b.pid().state().previous_jc);
  EXPECT_EQ(a.pid().state().p_ema, b.pid().state().p_ema);
  EXPECT_EQ(a.pid().state().d_history, b.pid().state().d_history);
  EXPECT_EQ(a.pid().state().updates, b.pid().state().updates);
  EXPECT_EQ(a.lagrange().state().lambda, b.lagrange().state().lambda);
  EXPECT_EQ(a.lagrange().state().first_moment, b.lagrange().state().first_moment);
  EXPECT_EQ(a.lagrange().state().second_moment, b.lagrange().state().second_moment);
  EXPECT_EQ(a.lagrange().state().steps, b.lagrange().state().steps);
  EXPECT_EQ(a.jc_window(), b.jc_window());
  EXPECT_EQ(a.env_steps(), b.env_steps());
  EXPECT_EQ(a.grad_steps(), b.grad_steps());
  EXPECT_EQ(a.episodes(), b.episodes());
  EXPECT_EQ(a.buffer().size(), b.buffer().size());
  const auto floats = static_cast<std::size_t>(a.buffer().size() * a.buffer().stride());
  EXPECT_TRUE(std::equal(a.buffer().values(), a.buffer().values() + floats, b.buffer().values()));
  const auto flag_bytes = static_cast<std::size_t>(a.buffer().size() * 4);
  EXPECT_TRUE(std::equal(a.buffer().flags(), a.buffer().flags() + flag_bytes, b.buffer().flags()));
  EXPECT_EQ(a.buffer().next_index(), b.buffer().next_index());
}

TEST(Checkpoint, RoundTripRestoresEverything) {
  auto agent = make_agent(Algorithm::kPasacPidLag);
  Rng data(1);
  feed(*agent, 40, data);
  for (int i = 0; i < 5; ++i) agent->update();
  const std::string path = temp_path("round_trip.ckpt");
  agent->save_checkpoint(path, true);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  auto loaded = PasacAgent::load_checkpoint(path);
  expect_same_state(*agent, *loaded);
  EXPECT_GT(agent->lambda(), 0.0);
  const std::array<double, 10> s{5, 50, 5, 50, 5, 50, 5, 50, 5, 0};
  const auto a1 = agent->act(s, true, false);
  const auto a2 = loaded->act(s, true, false);
  EXPECT_EQ(a1.accel_mps2, a2.accel_mps2);
  EXPECT_EQ(a1.lane_change, a2.lane_change);
  std::filesystem::remove(path);
}

TEST(Checkpoint, WithoutBufferIsSmallAndKeepsWeights) {
  auto agent = make_agent(Algorithm::kPasac);
  Rng data(1);
  feed(*agent, 30, data);
  agent->update();
  const std::string with = temp_path("with.ckpt"), without = temp_path("without.ckpt");
  agent->save_checkpoint(with, true);
  agent->save_checkpoint(without, false);
  EXPECT_LT(std::filesystem::file_size(without), std::filesystem::file_size(with));
  auto loaded = PasacAgent::load_checkpoint(without);
  EXPECT_TRUE(loaded->learner().actor.params() == agent->learner().actor.params());
  EXPECT_EQ(loaded->buffer().size(), 0);
  std::filesystem::remove(with);
  std::filesystem::remove(without);
}

class CorruptFile : public ::testing::Test {
 protected:
  void SetUp() override {
    auto agent = make_agent(Algorithm::kPasacPidLag);
    Rng data(2);
    feed(*agent, 20, data);
    path = temp_path("corrupt.ckpt");
    agent->save_checkpoint(path, true);
    bytes = read_bytes(path);
  }
  void TearDown() override { std::filesystem::remove(path); }
  // Message of the CheckpointError raised by loading the current file.
  std::string load_error() {
    try {
      PasacAgent::load_checkpoint(path);
    } catch (const CheckpointError& e) {
      return e.what();
    }
    return "loaded without error";
  }
  std::string path;
  std::string bytes;
};

TEST_F(CorruptFile, FlippedPayloadByteFailsTheChecksum) {
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x10);
  write_bytes(path, bytes);
  EXPECT_NE(load_error().find("checksum"), std::string::npos) << load_error();
}

TEST_F(CorruptFile, TruncatedFileIsRefused) {
  write_bytes(path, bytes.substr(0, bytes.size() - 100));
  EXPECT_NE(load_error().find("truncated"), std::string::npos) << load_error();
  write_bytes(path, bytes.substr(0, 10));
  EXPECT_NE(load_error().find("truncated"), std::string::npos) << load_error();
}

TEST_F(CorruptFile, OtherVersionIsRefused) {
  bytes[8] = static_cast<char>(bytes[8] + 1);
  write_bytes(path, bytes);
  EXPECT_NE(load_error().find("unsupported version 9"), std::string::npos) << load_error();
}

TEST_F(CorruptFile, WrongMagicIsRefused) {
  bytes[0] = 'X';
  write_bytes(path, bytes);
  EXPECT_NE(load_error().find("magic"), std::string::npos) << load_error();
}

TEST_F(CorruptFile, MissingFileIsRefused) {
  std::filesystem::remove(path);
  EXPECT_NE(load_error().find("cannot open"), std::string::npos) << load_error();
}

TEST(Checkpoint, RestoreRefusesOtherAlgorithmAndShapes) {
  auto pasac = make_agent(Algorithm::kPasac);
  const std::string path = temp_path("mismatch.ckpt");
  pasac->save_checkpoint(path, false);
  auto pidlag = make_agent(Algorithm::kPasacPidLag);
  try {
    pidlag->restore_checkpoint(path);
    ADD_FAILURE() << "restored a PASAC checkpoint into a PASAC-PIDLag agent";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("algorithm pasac does not match"), std::string::npos) << e.what();
  }
  PasacConfig wider = tiny_agent_config(Algorithm::kPasac);
  wider.critic_hidden = {32, 16};
  PasacAgent other(wider, test::state_low(), test::state_high());
  try {
    other.restore_checkpoint(path);
    ADD_FAILURE() << "restored into different shapes";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("hidden layer sizes"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(make_agent(Algorithm::kPasac)->restore_checkpoint(path));
  std::filesystem::remove(path);
}

TEST(Checkpoint, ResumeContinuesTheSameRunBitForBit) {
  const int total = 12, before = 5;
  auto straight = make_agent(Algorithm::kPasacPidLag);
  auto first = make_agent(Algorithm::kPasacPidLag);
  Rng data_a(4), data_b(4);
  feed(*straight, 30, data_a);
  feed(*first, 30, data_b);
  for (int i = 0; i < total; ++i) {
    straight->update();
    if (i == 7) straight->record_episode_cost(2.5);
  }
  for (int i = 0; i < before; ++i) first->update();
  const std::string path = temp_path("resume.ckpt");
  first->save_checkpoint(path, true);
  first.reset();
  auto resumed = PasacAgent::load_checkpoint(path);
  for (int i = before; i < total; ++i) {
    resumed->update();
    if (i == 7) resumed->record_episode_cost(2.5);
  }
  expect_same_state(*straight, *resumed);
  // Acting draws from the restored act RNG as well.
  const std::array<double, 10> s{5, 50, 5, 50, 5, 50, 5, 50, 5, 0};
  EXPECT_EQ(straight->act(s, true, false).accel_mps2, resumed->act(s, true, false).accel_mps2);
  std::filesystem::remove(path);
}

TEST(Policy, ExportedPolicyActsLikeTheAgent) {
  auto agent = make_agent(Algorithm::kPasacPidLag);
  Rng data(6);
  feed(*agent, 30, data);
  for (int i = 0; i < 3; ++i) agent->update();
  const std::string path = temp_path("policy.bin");
  agent->export_policy(path);
  Policy policy = Policy::load(path);
  Rng rng(1);
  Rng states(8);
  for (int i = 0; i < 20; ++i) {
    std::array<double, 10> s{};
    for (auto& x : s) x = states.uniform(0, 30);
    const bool allowed = i % 2 == 0;
    const auto a = agent->act(s, allowed, true);
    const auto b = policy.act(s, allowed, true, rng);
    EXPECT_EQ(a.accel_mps2, b.accel_mps2);
    EXPECT_EQ(a.lane_change, b.lane_change);
  }
  // copy_policy_to follows later updates.
  agent->update();
  agent->copy_policy_to(policy);
  EXPECT_TRUE(policy.actor().params() == agent->learner().actor.params());
  // A corrupt policy file is refused.
  std::string bytes = read_bytes(path);
  bytes[bytes.size() - 20] = static_cast<char>(bytes[bytes.size() - 20] ^ 1);
  write_bytes(path, bytes);
  EXPECT_THROW(Policy::load(path), CheckpointError);
  std::array<double, 3> short_state{};
  EXPECT_THROW(policy.act(short_state, true, true, rng), std::invalid_argument);
  std::filesystem::remove(path);
}

constexpr std::size_t kContainerHeader = 8 + 4 + 8 + 8;  // magic, version, payload size, checksum, bytes
// Bytes version 5 adds at the end of a policy payload and after the version-4 config fields of a checkpoint:
// the longitudinal shield (u8, f64, f64) and the actuator lag (f64).
constexpr std::size_t kVersion5Bytes = 1 + 8 + 8 + 8;
// Bytes version 6 adds after the version-5 config fields of a checkpoint: the lane-change head's loss (u32).
constexpr std::size_t kVersion6CheckpointBytes = 4;
// Bytes version 7 adds after the version-6 config fields of a checkpoint: the action smoothness weight (f64).
constexpr std::size_t kVersion7CheckpointBytes = 8;
// Bytes version 8 adds after the version-7 config fields of a checkpoint: pid.lambda_max, lag.lambda_lr and
// penalty.lambda (f64 each).
constexpr std::size_t kVersion8ConfigBytes = 3 * 8;
// Bytes version 8 adds after the PID state of a checkpoint: the Lag state, lambda and Adam's moments (f64) and its
// step count (u64).
constexpr std::size_t kVersion8StateBytes = 4 * 8;

// A container rewritten as an older `version` without its last `drop` payload bytes (the fields later
// versions added).
void rewrite_as_version(const std::string& path, const char (&magic)[9], std::uint32_t version, std::size_t drop) {
  const std::string bytes = read_bytes(path);
  ASSERT_GT(bytes.size(), kContainerHeader + drop);
  write_container_atomic(path, magic, version, bytes.substr(kContainerHeader, bytes.size() - kContainerHeader - drop));
}

TEST(Policy, KeepsTheLaneChangeShieldAndReadsVersion1Files) {
  PasacConfig config = tiny_agent_config(Algorithm::kPasac);
  DrivingSettings driving;
  driving.lane_change_shield = {true, 12.5, 3.0};
  PasacAgent agent(config, test::state_low(), test::state_high(), driving);
  const std::string path = temp_path("shielded.lcp");
  agent.export_policy(path);
  const Policy shielded = Policy::load(path);
  EXPECT_TRUE(shielded.shield().enabled);
  EXPECT_EQ(shielded.shield().min_gap_m, 12.5);
  EXPECT_EQ(shielded.shield().min_ttc_s, 3.0);
  // A policy file of version 1 (before the shield) loads with the shield off and the same actor.
  rewrite_as_version(path, "LCPOLICY", 1, 1 + 8 + 8 + 1 + 4 + 4 + kVersion5Bytes);
  const Policy old = Policy::load(path);
  EXPECT_FALSE(old.shield().enabled);
  EXPECT_TRUE(old.actor().params() == shielded.actor().params());
  // A checkpoint keeps the shield too.
  const std::string ck = temp_path("shielded.ckpt");
  agent.save_checkpoint(ck, false);
  EXPECT_TRUE(PasacAgent::load_checkpoint(ck)->driving().lane_change_shield.enabled);
  EXPECT_EQ(PasacAgent::load_checkpoint(ck)->driving().lane_change_shield.min_gap_m, 12.5);
  std::filesystem::remove(path);
  std::filesystem::remove(ck);
}

TEST(Policy, KeepsTheEgoLaneChangeModeAndReadsVersion2FilesWithMode0) {
  PasacConfig config = tiny_agent_config(Algorithm::kPasac);
  DrivingSettings driving;
  driving.ego_lane_change_mode = 512;
  driving.lane_change_shield = {true, 12.5, 3.0};
  PasacAgent agent(config, test::state_low(), test::state_high(), driving);
  EXPECT_EQ(agent.make_policy().ego_lane_change_mode(), 512);
  const std::string path = temp_path("mode512.lcp");
  agent.export_policy(path);
  const Policy loaded = Policy::load(path);
  EXPECT_EQ(loaded.ego_lane_change_mode(), 512);
  // A policy file of version 2 (before the mode) loads with mode 0, its shield and the same actor.
  rewrite_as_version(path, "LCPOLICY", 2, 4 + 4 + kVersion5Bytes);
  const Policy old = Policy::load(path);
  EXPECT_EQ(old.ego_lane_change_mode(), 0);
  EXPECT_TRUE(old.shield().enabled);
  EXPECT_EQ(old.shield().min_gap_m, 12.5);
  EXPECT_TRUE(old.actor().params() == loaded.actor().params());
  std::filesystem::remove(path);
  // A mode outside [0, 4095] is refused, in an agent's settings and in a policy.
  DrivingSettings bad = driving;
  bad.ego_lane_change_mode = 4096;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  EXPECT_THROW(PasacAgent(config, test::state_low(), test::state_high(), bad), std::invalid_argument);
  DrivingSettings bad_mode;
  bad_mode.ego_lane_change_mode = -1;
  EXPECT_THROW(Policy(loaded.actor(), loaded.normalizer(), loaded.heads(), bad_mode), std::invalid_argument);
}

// Offset of the ego's lane-change mode (version 3) in a checkpoint payload: the config echo before it
// (README, "Checkpoint format").
std::size_t mode_offset(const PasacConfig& c) {
  return 4 + 4 + 7 * 8 + 4 + 8 + 8 + 8 + (4 + 4 * c.actor_hidden.size()) + (4 + 4 * c.critic_hidden.size()) + 4 * 8 + 3 +
         5 * 8 + 4 + 4 + 8 + (1 + 8 + 8 + 1);
}

// Bytes at the end of a checkpoint payload of `agent` after the PID state (versions 1 to 7) or the Lag state
// (version 8): the Jc window, the counters, the RNGs, the buffer flag and the buffer (if saved with it).
std::size_t tail_bytes(const PasacAgent& agent, bool with_buffer) {
  const auto& buffer = agent.buffer();
  std::size_t tail = 4 + 8 * agent.jc_window().size() + 3 * 8 + 3 * 4 * 8 + 1;
  if (with_buffer) tail += 8 + 8 + 8 + static_cast<std::size_t>(buffer.size() * (buffer.stride() * 4 + 4));
  return tail;
}

// A checkpoint payload of `agent` without the fields version 8 added: the kVersion8ConfigBytes after the version-7
// config field and the Lag state after the PID state.
std::string without_version8_fields(const std::string& payload, const PasacAgent& agent, bool with_buffer) {
  const std::size_t config_at =
      mode_offset(agent.config()) + 4 + 24 + kVersion5Bytes + kVersion6CheckpointBytes + kVersion7CheckpointBytes;
  double lambda_max = -1.0, lambda_lr = -1.0;
  std::memcpy(&lambda_max, payload.data() + config_at, 8);
  std::memcpy(&lambda_lr, payload.data() + config_at + 8, 8);
  EXPECT_EQ(lambda_max, agent.config().pid.lambda_max) << "the version-8 config fields are not where expected";
  EXPECT_EQ(lambda_lr, agent.config().lag.lambda_lr) << "the version-8 config fields are not where expected";
  const std::size_t state_at = payload.size() - tail_bytes(agent, with_buffer) - kVersion8StateBytes;
  double lambda = -1.0;
  std::memcpy(&lambda, payload.data() + state_at, 8);
  EXPECT_EQ(lambda, agent.lagrange().lambda()) << "the Lag state is not where expected";
  return payload.substr(0, config_at) +
         payload.substr(config_at + kVersion8ConfigBytes, state_at - config_at - kVersion8ConfigBytes) +
         payload.substr(state_at + kVersion8StateBytes);
}

// A checkpoint payload of `agent` without the fields versions 4 to 8 added: those of version 8, then the 24 +
// kVersion5Bytes + kVersion6CheckpointBytes + kVersion7CheckpointBytes bytes after the ego's lane-change mode (PID
// smoothing, phase input; longitudinal shield, lag; the lane-change head's loss; the smoothness weight) and, after
// the PID state, p_ema and the D history, which the Jc window, the counters, the RNGs and the buffer (if saved with
// it) follow.
std::string without_version4_fields(const std::string& v8_payload, const PasacAgent& agent, bool with_buffer) {
  const std::string payload = without_version8_fields(v8_payload, agent, with_buffer);
  const std::size_t config_at = mode_offset(agent.config()) + 4;
  std::int32_t delay = 0;
  std::memcpy(&delay, payload.data() + config_at + 16, 4);
  EXPECT_EQ(delay, agent.config().pid.d_delay_updates) << "the version-4 config fields are not where expected";
  const std::size_t tail = tail_bytes(agent, with_buffer);
  const std::size_t pid_fields = 8 + 4 + 8 * agent.pid().state().d_history.size();
  const std::size_t pid_at = payload.size() - tail - pid_fields;
  const std::size_t config_fields = 24 + kVersion5Bytes + kVersion6CheckpointBytes + kVersion7CheckpointBytes;
  return payload.substr(0, config_at) + payload.substr(config_at + config_fields, pid_at - config_at - config_fields) +
         payload.substr(pid_at + pid_fields);
}

// A checkpoint payload of `agent` without the fields versions 7 and 8 added (the version-7 one after the version-6
// config fields).
std::string without_version7_fields(const std::string& v8_payload, const PasacAgent& agent, bool with_buffer) {
  const std::string payload = without_version8_fields(v8_payload, agent, with_buffer);
  const std::size_t at = mode_offset(agent.config()) + 4 + 24 + kVersion5Bytes + kVersion6CheckpointBytes;
  double weight = -1.0;
  std::memcpy(&weight, payload.data() + at, 8);
  EXPECT_EQ(weight, agent.config().action_smoothness_weight) << "the version-7 config field is not where expected";
  return payload.substr(0, at) + payload.substr(at + kVersion7CheckpointBytes);
}

// A checkpoint payload of `agent` without the fields versions 6 to 8 added (those of 6 and 7 after the version-5
// config fields).
std::string without_version6_fields(const std::string& v8_payload, const PasacAgent& agent, bool with_buffer) {
  const std::string payload = without_version8_fields(v8_payload, agent, with_buffer);
  const std::size_t at = mode_offset(agent.config()) + 4 + 24 + kVersion5Bytes;
  std::uint32_t code = 99;
  std::memcpy(&code, payload.data() + at, 4);
  EXPECT_EQ(code, static_cast<std::uint32_t>(agent.config().lane_change_head_loss))
      << "the version-6 config field is not where expected";
  return payload.substr(0, at) + payload.substr(at + kVersion6CheckpointBytes + kVersion7CheckpointBytes);
}

// A checkpoint payload of `agent` without the fields versions 5 to 8 added (those of 5 to 7 after the version-4
// config fields).
std::string without_version5_fields(const std::string& v8_payload, const PasacAgent& agent, bool with_buffer) {
  const std::string payload = without_version8_fields(v8_payload, agent, with_buffer);
  const std::size_t at = mode_offset(agent.config()) + 4 + 24;
  return payload.substr(0, at) + payload.substr(at + kVersion5Bytes + kVersion6CheckpointBytes + kVersion7CheckpointBytes);
}

TEST(Policy, KeepsTheLongitudinalShieldAndTheLagAndReadsVersion4Files) {
  PasacConfig config = tiny_agent_config(Algorithm::kPasacPidLag);
  DrivingSettings driving;
  driving.longitudinal_shield = {true, 3.5, 0.75};
  driving.accel_lag_alpha = 0.25;
  PasacAgent agent(config, test::state_low(), test::state_high(), driving);
  const std::string path = temp_path("longitudinal.lcp");
  agent.export_policy(path);
  const Policy loaded = Policy::load(path);
  EXPECT_TRUE(loaded.driving().longitudinal_shield.enabled);
  EXPECT_EQ(loaded.driving().longitudinal_shield.min_gap_m, 3.5);
  EXPECT_EQ(loaded.driving().longitudinal_shield.brake_mps2, 0.75);
  EXPECT_EQ(loaded.driving().accel_lag_alpha, 0.25);
  // A checkpoint keeps them, and so does the policy made from it (`agent export`, `agent watch`).
  const std::string ck = temp_path("longitudinal.ckpt"), ck4 = temp_path("longitudinal_v4.ckpt");
  agent.save_checkpoint(ck, false);
  const auto restored = PasacAgent::load_checkpoint(ck);
  EXPECT_EQ(restored->driving().accel_lag_alpha, 0.25);
  EXPECT_EQ(restored->make_policy().driving().longitudinal_shield.min_gap_m, 3.5);
  // Version-4 files (before these fields) load with the shield off and no lag, the same actor.
  rewrite_as_version(path, "LCPOLICY", 4, kVersion5Bytes);
  const Policy old = Policy::load(path);
  EXPECT_FALSE(old.driving().longitudinal_shield.enabled);
  EXPECT_EQ(old.driving().accel_lag_alpha, 1.0);
  EXPECT_TRUE(old.actor().params() == loaded.actor().params());
  write_container_atomic(ck4, "LCPASACK", 4, without_version5_fields(read_bytes(ck).substr(kContainerHeader), agent, false));
  const auto old_ck = PasacAgent::load_checkpoint(ck4);
  EXPECT_FALSE(old_ck->driving().longitudinal_shield.enabled);
  EXPECT_EQ(old_ck->driving().accel_lag_alpha, 1.0);
  EXPECT_TRUE(old_ck->learner().actor.params() == restored->learner().actor.params());
  // Resuming with another lag or shield is refused, naming what differs.
  DrivingSettings other_lag = driving;
  other_lag.accel_lag_alpha = 1.0;
  PasacAgent unlagged(config, test::state_low(), test::state_high(), other_lag);
  try {
    unlagged.restore_checkpoint(ck);
    ADD_FAILURE() << "restored a lag-0.25 checkpoint into an agent without a lag";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("accel_lag_alpha 0.250000 does not match this agent's 1.000000"),
              std::string::npos) << e.what();
  }
  DrivingSettings other_gap = driving;
  other_gap.longitudinal_shield.min_gap_m = 2.0;
  PasacAgent wider(config, test::state_low(), test::state_high(), other_gap);
  EXPECT_THROW(wider.restore_checkpoint(ck), CheckpointError);
  PasacAgent same(config, test::state_low(), test::state_high(), driving);
  EXPECT_NO_THROW(same.restore_checkpoint(ck));
  // Out-of-range settings are refused, in an agent's settings and in a policy.
  DrivingSettings bad = driving;
  bad.accel_lag_alpha = 0.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  EXPECT_THROW(PasacAgent(config, test::state_low(), test::state_high(), bad), std::invalid_argument);
  bad = driving;
  bad.longitudinal_shield.min_gap_m = -1.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  DrivingSettings lagless = loaded.driving();
  lagless.accel_lag_alpha = 1.5;
  EXPECT_THROW(Policy(loaded.actor(), loaded.normalizer(), loaded.heads(), lagless), std::invalid_argument);
  for (const auto& p : {path, ck, ck4}) std::filesystem::remove(p);
}

TEST(Checkpoint, ReadsVersion3FilesAndContinuesAsTheVersion4File) {
  // A PIDLag run mid-way, with its buffer: the version-3 file (without the smoothing and phase fields) loads
  // with the neutral smoothing state and continues bit for bit like the file it came from.
  auto agent = make_agent(Algorithm::kPasacPidLag);
  Rng data(8);
  feed(*agent, 40, data);
  for (int i = 0; i < 6; ++i) agent->update();
  ASSERT_GT(agent->pid().state().updates, 0u);
  const std::string ck = temp_path("v4.ckpt"), ck3 = temp_path("v3.ckpt");
  agent->save_checkpoint(ck, true);
  write_container_atomic(ck3, "LCPASACK", 3, without_version4_fields(read_bytes(ck).substr(kContainerHeader), *agent, true));
  auto now = PasacAgent::load_checkpoint(ck);
  auto old = PasacAgent::load_checkpoint(ck3);
  expect_same_state(*now, *old);
  EXPECT_EQ(old->config().pid.delta_p_ema_alpha, 0.0);
  EXPECT_EQ(old->config().pid.d_delay_updates, 1);
  EXPECT_EQ(old->config().phase_input, PhaseInput::kNone);
  auto restored = make_agent(Algorithm::kPasacPidLag);
  restored->restore_checkpoint(ck3);
  for (int i = 0; i < 8; ++i) {
    for (auto* a : {now.get(), old.get(), restored.get()}) {
      a->update();
      if (i == 3) a->record_episode_cost(4.0);
    }
  }
  expect_same_state(*now, *old);
  expect_same_state(*now, *restored);
  std::filesystem::remove(ck);
  std::filesystem::remove(ck3);
}

TEST(Checkpoint, ResumeWithSmoothedPidAndPhaseInputContinuesBitForBit) {
  PasacConfig config = tiny_agent_config(Algorithm::kPasacPidLag);
  config.pid.delta_p_ema_alpha = 0.95;
  config.pid.delta_d_ema_alpha = 0.9;
  config.pid.d_delay_updates = 4;
  config.pid.kd = 0.5;
  config.phase_input = PhaseInput::kMask;
  PasacAgent straight(config, test::state_low(), test::state_high());
  auto first = std::make_unique<PasacAgent>(config, test::state_low(), test::state_high());
  Rng data_a(4), data_b(4);
  feed(straight, 30, data_a);
  feed(*first, 30, data_b);
  const int total = 14, before = 6;
  for (int i = 0; i < total; ++i) {
    straight.update();
    if (i % 3 == 2) straight.record_episode_cost(1.5 * i);
  }
  for (int i = 0; i < before; ++i) {
    first->update();
    if (i % 3 == 2) first->record_episode_cost(1.5 * i);
  }
  ASSERT_EQ(first->pid().state().d_history.size(), 3u);
  const std::string path = temp_path("resume_smoothed.ckpt");
  first->save_checkpoint(path, true);
  first.reset();
  auto resumed = PasacAgent::load_checkpoint(path);
  EXPECT_EQ(resumed->config().pid.d_delay_updates, 4);
  EXPECT_EQ(resumed->config().pid.delta_p_ema_alpha, 0.95);
  for (int i = before; i < total; ++i) {
    resumed->update();
    if (i % 3 == 2) resumed->record_episode_cost(1.5 * i);
  }
  expect_same_state(straight, *resumed);
  // A run with a shorter delay cannot take that D history.
  PasacConfig shorter = config;
  shorter.pid.d_delay_updates = 2;
  PasacAgent other(shorter, test::state_low(), test::state_high());
  EXPECT_THROW(other.restore_checkpoint(path), CheckpointError);
  std::filesystem::remove(path);
}

// Loading the checkpoint at path throws CheckpointError with a message containing needle.
void expect_checkpoint_refused(const std::string& path, const std::string& needle) {
  try {
    PasacAgent::load_checkpoint(path);
    ADD_FAILURE() << "loaded " << path << ", expected an error naming " << needle;
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Checkpoint, KeepsTheLaneChangeHeadLossAndReadsVersion5FilesAsReverseKl) {
  // A PIDLag run mid-way, with its buffer and the forward-KL head: the checkpoint keeps the loss; its version-5
  // form (without the field) loads with the paper's reverse KL and the same state otherwise.
  PasacConfig config = tiny_agent_config(Algorithm::kPasacPidLag);
  config.lane_change_head_loss = LaneChangeHeadLoss::kForwardKl;
  PasacAgent agent(config, test::state_low(), test::state_high());
  Rng data(9);
  feed(agent, 40, data);
  for (int i = 0; i < 4; ++i) agent.update();
  const std::string ck = temp_path("forward_kl.ckpt"), ck5 = temp_path("forward_kl_v5.ckpt");
  agent.save_checkpoint(ck, true);
  const auto loaded = PasacAgent::load_checkpoint(ck);
  EXPECT_EQ(loaded->config().lane_change_head_loss, LaneChangeHeadLoss::kForwardKl);
  expect_same_state(agent, *loaded);
  write_container_atomic(ck5, "LCPASACK", 5, without_version6_fields(read_bytes(ck).substr(kContainerHeader), agent, true));
  const auto old = PasacAgent::load_checkpoint(ck5);
  EXPECT_EQ(old->config().lane_change_head_loss, LaneChangeHeadLoss::kReverseKl);
  expect_same_state(agent, *old);
  // An unknown code is refused, naming the field.
  std::string bad = read_bytes(ck).substr(kContainerHeader);
  const std::size_t at = mode_offset(config) + 4 + 24 + kVersion5Bytes;
  bad[at] = 7;
  write_container_atomic(ck5, "LCPASACK", 6, bad);
  expect_checkpoint_refused(ck5, "unknown lane_change_head_loss code 7");
  std::filesystem::remove(ck);
  std::filesystem::remove(ck5);
}

TEST(Checkpoint, KeepsTheSmoothnessWeightAndReadsVersion6FilesWithoutIt) {
  // A PASAC run mid-way with the smoothness term: the checkpoint keeps its weight and resumes bit for bit; its
  // version-6 form (without the field) loads with no term (the paper) and the same state otherwise.
  PasacConfig config = tiny_agent_config(Algorithm::kPasac);
  config.action_smoothness_weight = 0.5;
  PasacAgent agent(config, test::state_low(), test::state_high());
  Rng data(4);
  feed(agent, 40, data);
  for (int i = 0; i < 4; ++i) agent.update();
  const std::string ck = temp_path("smooth.ckpt"), ck6 = temp_path("smooth_v6.ckpt");
  agent.save_checkpoint(ck, true);
  const auto loaded = PasacAgent::load_checkpoint(ck);
  EXPECT_EQ(loaded->config().action_smoothness_weight, 0.5);
  expect_same_state(agent, *loaded);
  const UpdateMetrics a = agent.update(), b = loaded->update();
  EXPECT_EQ(a.actor.actor_loss, b.actor.actor_loss);
  EXPECT_GT(a.actor.smoothness_loss, 0.0);
  EXPECT_TRUE(agent.learner().actor.params() == loaded->learner().actor.params());
  write_container_atomic(ck6, "LCPASACK", 6, without_version7_fields(read_bytes(ck).substr(kContainerHeader), agent, true));
  const auto old = PasacAgent::load_checkpoint(ck6);
  EXPECT_EQ(old->config().action_smoothness_weight, 0.0);
  // A negative or non-finite weight is refused, in a config and in a checkpoint, naming the field.
  PasacConfig bad = config;
  bad.action_smoothness_weight = -0.1;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad.action_smoothness_weight = std::nan("");
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  std::string payload = read_bytes(ck).substr(kContainerHeader);
  const double negative = -1.0;
  std::memcpy(payload.data() + mode_offset(config) + 4 + 24 + kVersion5Bytes + kVersion6CheckpointBytes, &negative, 8);
  write_container_atomic(ck6, "LCPASACK", 7, payload);
  expect_checkpoint_refused(ck6, "action_smoothness_weight");
  std::filesystem::remove(ck);
  std::filesystem::remove(ck6);
}

TEST(Checkpoint, KeepsTheEgoLaneChangeModeAndReadsVersion2FilesWithMode0) {
  PasacConfig config = tiny_agent_config(Algorithm::kPasacPidLag);
  DrivingSettings driving;
  driving.ego_lane_change_mode = 512;
  PasacAgent agent(config, test::state_low(), test::state_high(), driving);
  const std::string ck = temp_path("mode512.ckpt");
  agent.save_checkpoint(ck, false);
  const auto loaded = PasacAgent::load_checkpoint(ck);
  EXPECT_EQ(loaded->driving().ego_lane_change_mode, 512);
  EXPECT_EQ(loaded->make_policy().ego_lane_change_mode(), 512);  // what `agent export` and `agent watch` use
  // Resuming with another mode is refused, naming both.
  DrivingSettings other = driving;
  other.ego_lane_change_mode = 0;
  PasacAgent mode0(config, test::state_low(), test::state_high(), other);
  try {
    mode0.restore_checkpoint(ck);
    ADD_FAILURE() << "restored a mode-512 checkpoint into a mode-0 agent";
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("ego_lane_change_mode 512 does not match this agent's 0"), std::string::npos)
        << e.what();
  }
  // A version-2 checkpoint (before the mode): the mode-0 agent's file without the 4 bytes of its mode, the
  // only bytes in which it differs from the mode-512 file.
  const std::string ck0 = temp_path("mode0.ckpt");
  mode0.save_checkpoint(ck0, false);
  const std::string with_512 = read_bytes(ck).substr(kContainerHeader), with_0 = read_bytes(ck0).substr(kContainerHeader);
  ASSERT_EQ(with_512.size(), with_0.size());
  const auto differs = std::mismatch(with_512.begin(), with_512.end(), with_0.begin());
  const auto at = static_cast<std::size_t>(differs.first - with_512.begin()) - 1;  // 512 = 00 02 00 00 (little-endian)
  ASSERT_EQ(with_512.substr(at, 4), std::string("\x00\x02\x00\x00", 4));
  ASSERT_EQ(with_512.substr(at + 4), with_0.substr(at + 4));
  const std::string v3 = without_version4_fields(with_0, mode0, false);
  write_container_atomic(ck0, "LCPASACK", 2, v3.substr(0, at) + v3.substr(at + 4));
  const auto old = PasacAgent::load_checkpoint(ck0);
  EXPECT_EQ(old->driving().ego_lane_change_mode, 0);
  EXPECT_TRUE(old->learner().actor.params() == loaded->learner().actor.params());
  std::filesystem::remove(ck);
  std::filesystem::remove(ck0);
}

TEST(Policy, ActorBlindToItsAccelerationIgnoresAEgoAndKeepsTheSetting) {
  for (const bool sees : {true, false}) {
    PasacConfig config = tiny_agent_config(Algorithm::kPasacPidLag);
    config.actor_sees_accel = sees;
    PasacAgent agent(config, test::state_low(), test::state_high());
    Rng data(3);
    feed(agent, 40, data);
    for (int i = 0; i < 3; ++i) agent.update();
    const std::string path = temp_path("blind.lcp");
    agent.export_policy(path);
    Policy policy = Policy::load(path);
    EXPECT_EQ(policy.heads().actor_sees_accel, sees);
    Rng rng(1);
    std::array<double, 10> s{5, 50, 5, 50, 5, 50, 5, 50, 5, -3.0};
    const double braking = policy.act(s, true, true, rng).accel_mps2;
    EXPECT_EQ(agent.act(s, true, true).accel_mps2, braking);
    s[9] = 3.0;  // only a_ego differs
    const double accelerating = policy.act(s, true, true, rng).accel_mps2;
    if (sees)
      EXPECT_NE(braking, accelerating);
    else
      EXPECT_EQ(braking, accelerating);
    const std::string ck = temp_path("blind.ckpt");
    agent.save_checkpoint(ck, false);
    EXPECT_EQ(PasacAgent::load_checkpoint(ck)->config().actor_sees_accel, sees);
    std::filesystem::remove(path);
    std::filesystem::remove(ck);
  }
}

// A PASAC-Lag config whose multiplier moves visibly in a few updates (feed's episode costs average 2.5).
PasacConfig lag_config() {
  PasacConfig config = tiny_agent_config(Algorithm::kPasacLag);
  config.pid.cost_limit = 1.0;
  config.pid.lambda_init = 0.2;
  config.pid.lambda_max = 5.0;
  config.lag.lambda_lr = 0.03;
  return config;
}

TEST(Checkpoint, LagResumeContinuesTheSameRunBitForBit) {
  const int total = 16, before = 7;
  PasacAgent straight(lag_config(), test::state_low(), test::state_high());
  auto first = std::make_unique<PasacAgent>(lag_config(), test::state_low(), test::state_high());
  Rng data_a(5), data_b(5);
  feed(straight, 30, data_a);
  feed(*first, 30, data_b);
  // Costs below the limit from update 10 on: lambda turns and Adam's moments carry the history.
  auto cost_after = [](int i) { return i >= 10 ? 0.1 : 3.0; };
  for (int i = 0; i < total; ++i) {
    straight.update();
    if (i % 2 == 1) straight.record_episode_cost(cost_after(i));
  }
  for (int i = 0; i < before; ++i) {
    first->update();
    if (i % 2 == 1) first->record_episode_cost(cost_after(i));
  }
  ASSERT_GT(first->lagrange().state().steps, 0u);
  ASSERT_NE(first->lambda(), 0.2);
  const std::string path = temp_path("resume_lag.ckpt");
  first->save_checkpoint(path, true);
  first.reset();
  auto resumed = PasacAgent::load_checkpoint(path);
  EXPECT_EQ(resumed->config().algorithm, Algorithm::kPasacLag);
  EXPECT_EQ(resumed->config().lag.lambda_lr, 0.03);
  for (int i = before; i < total; ++i) {
    const UpdateMetrics m = resumed->update();
    EXPECT_EQ(m.lambda, resumed->lagrange().lambda());
    if (i % 2 == 1) resumed->record_episode_cost(cost_after(i));
  }
  expect_same_state(straight, *resumed);
  EXPECT_EQ(straight.lagrange().state().steps, static_cast<std::uint64_t>(total));
  EXPECT_EQ(straight.pid().state().updates, 0u);  // the PID stays idle in a Lag run
  // Restoring into a fresh Lag agent continues the same way; the acting RNG too.
  PasacAgent restored(lag_config(), test::state_low(), test::state_high());
  restored.restore_checkpoint(path);
  for (int i = before; i < total; ++i) {
    restored.update();
    if (i % 2 == 1) restored.record_episode_cost(cost_after(i));
  }
  expect_same_state(straight, restored);
  const std::array<double, 10> s{5, 50, 5, 50, 5, 50, 5, 50, 5, 0};
  EXPECT_EQ(straight.act(s, true, false).accel_mps2, restored.act(s, true, false).accel_mps2);
  std::filesystem::remove(path);
}

TEST(Checkpoint, RestoreRefusesAnotherCostAlgorithm) {
  PasacAgent lag(lag_config(), test::state_low(), test::state_high());
  const std::string path = temp_path("lag_mismatch.ckpt");
  lag.save_checkpoint(path, false);
  for (const Algorithm other : {Algorithm::kPasacPidLag, Algorithm::kPasacPenalty, Algorithm::kPasac}) {
    auto agent = make_agent(other);
    try {
      agent->restore_checkpoint(path);
      ADD_FAILURE() << "restored a pasac_lag checkpoint into a " << algorithm_name(other) << " agent";
    } catch (const CheckpointError& e) {
      EXPECT_NE(std::string(e.what()).find("algorithm pasac_lag does not match this agent's " + algorithm_name(other)),
                std::string::npos)
          << e.what();
    }
  }
  std::filesystem::remove(path);
}

TEST(Checkpoint, KeepsTheLagrangianSettingsAndReadsVersion7FilesWithDefaults) {
  // A PIDLag run mid-way with a bound on lambda: the checkpoint keeps lambda_max, the Lag step size and the fixed
  // penalty; its version-7 form (without them and the Lag state) loads with the defaults and the same state.
  PasacConfig config = tiny_agent_config(Algorithm::kPasacPidLag);
  config.pid.lambda_max = 0.04;
  config.lag.lambda_lr = 2e-3;
  config.penalty.lambda = 0.7;
  PasacAgent agent(config, test::state_low(), test::state_high());
  Rng data(12);
  feed(agent, 40, data);
  for (int i = 0; i < 6; ++i) agent.update();
  EXPECT_EQ(agent.lambda(), 0.04);  // the cost of feed's episodes drives the PID into its bound
  const std::string ck = temp_path("bounded.ckpt"), ck7 = temp_path("bounded_v7.ckpt");
  agent.save_checkpoint(ck, true);
  const auto loaded = PasacAgent::load_checkpoint(ck);
  EXPECT_EQ(loaded->config().pid.lambda_max, 0.04);
  EXPECT_EQ(loaded->config().lag.lambda_lr, 2e-3);
  EXPECT_EQ(loaded->config().penalty.lambda, 0.7);
  expect_same_state(agent, *loaded);
  write_container_atomic(ck7, "LCPASACK", 7, without_version8_fields(read_bytes(ck).substr(kContainerHeader), agent, true));
  const auto old = PasacAgent::load_checkpoint(ck7);
  EXPECT_EQ(old->config().pid.lambda_max, kUnboundedLambda);
  EXPECT_EQ(old->config().lag.lambda_lr, 1e-4);
  EXPECT_EQ(old->config().penalty.lambda, 1.0);
  EXPECT_EQ(old->lagrange().state().steps, 0u);
  EXPECT_EQ(old->lagrange().lambda(), config.pid.lambda_init);
  expect_same_state(agent, *old);
  // The default, unbounded lambda_max round-trips as +infinity.
  PasacAgent unbounded(tiny_agent_config(Algorithm::kPasacPidLag), test::state_low(), test::state_high());
  unbounded.save_checkpoint(ck, false);
  EXPECT_EQ(PasacAgent::load_checkpoint(ck)->config().pid.lambda_max, kUnboundedLambda);
  // A version-7 file cannot hold the algorithms version 8 added; a bad stored setting is refused, naming it.
  PasacAgent lag(lag_config(), test::state_low(), test::state_high());
  lag.save_checkpoint(ck, false);
  write_container_atomic(ck7, "LCPASACK", 7, without_version8_fields(read_bytes(ck).substr(kContainerHeader), lag, false));
  expect_checkpoint_refused(ck7, "unknown algorithm code 2 in a version-7 checkpoint");
  std::string payload = read_bytes(ck).substr(kContainerHeader);
  const double negative = -1.0;
  std::memcpy(payload.data() + mode_offset(lag.config()) + 4 + 24 + kVersion5Bytes + kVersion6CheckpointBytes +
                  kVersion7CheckpointBytes + 16,
              &negative, 8);
  write_container_atomic(ck7, "LCPASACK", PasacAgent::kCheckpointVersion, payload);
  expect_checkpoint_refused(ck7, "penalty.lambda must be a finite number >= 0");
  std::filesystem::remove(ck);
  std::filesystem::remove(ck7);
}

TEST(Checkpoint, PenaltyRunKeepsItsFixedLambda) {
  PasacConfig config = tiny_agent_config(Algorithm::kPasacPenalty);
  config.penalty.lambda = 2.5;
  PasacAgent agent(config, test::state_low(), test::state_high());
  Rng data(13);
  feed(agent, 40, data);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(agent.update().lambda, 2.5);
  const std::string ck = temp_path("penalty.ckpt");
  agent.save_checkpoint(ck, true);
  const auto loaded = PasacAgent::load_checkpoint(ck);
  EXPECT_EQ(loaded->config().algorithm, Algorithm::kPasacPenalty);
  EXPECT_EQ(loaded->lambda(), 2.5);
  expect_same_state(agent, *loaded);
  std::filesystem::remove(ck);
}

TEST(PasacAgent, RejectsBadConfigAndInput) {
  PasacConfig bad = tiny_agent_config(Algorithm::kPasac);
  bad.gamma = std::nan("");
  try {
    PasacAgent agent(bad, test::state_low(), test::state_high());
    ADD_FAILURE() << "accepted a NaN gamma";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gamma"), std::string::npos);
  }
  auto agent = make_agent(Algorithm::kPasac);
  EXPECT_THROW(agent->update(), std::logic_error);
  EXPECT_THROW(agent->record_episode_cost(INFINITY), std::invalid_argument);
  std::array<double, 10> s{};
  s[3] = NAN;
  EXPECT_THROW(agent->act(s, true, true), std::invalid_argument);
}

}  // namespace
}  // namespace lc::agent
