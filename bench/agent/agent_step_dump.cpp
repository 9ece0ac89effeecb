// Writes one PasacAgent::update() out to files, for an independent check of the step (torch_step_check.py):
// every network's parameters and Adam state before the step, the sampled replay rows (raw) and the scaled
// batch, the noise the step draws, the agent's losses, targets and parameter gradients, and every network
// after the step. The agent is seeded, fed random transitions and warmed up by a few updates first.
// usage: agent_step_dump --out DIR [--seed N] [--algorithm pasac|pasac_pidlag] [--batch N] [--hidden N] ...
// Writes DIR/manifest.json (config, scalars, and the name, type, shape and byte offset of every array) and
// DIR/arrays.bin (the arrays, little-endian, one after the other).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "blas_kernel.hpp"
#include "pasac_agent.hpp"

namespace {

using lc::agent::PasacAgent;
using lc::agent::PasacConfig;
using nlohmann::json;

// Appends arrays to arrays.bin and describes each one in the manifest.
class ArrayWriter {
 public:
  // Opens path for writing; throws std::runtime_error naming it when that fails.
  explicit ArrayWriter(const std::string& path) : out_(path, std::ios::binary | std::ios::trunc), path_(path) {
    if (!out_) throw std::runtime_error("cannot write " + path);
  }
  // Writes count values of type T under name with this shape (row-major, last index fastest).
  template <class T>
  void add(const std::string& name, const T* data, std::vector<std::int64_t> shape, const char* dtype) {
    std::int64_t count = 1;
    for (const auto d : shape) count *= d;
    const auto bytes = static_cast<std::streamsize>(static_cast<std::size_t>(count) * sizeof(T));
    out_.write(reinterpret_cast<const char*>(data), bytes);
    if (!out_) throw std::runtime_error("write to " + path_ + " failed (disk full?)");
    arrays_[name] = {{"dtype", dtype}, {"shape", shape}, {"offset", offset_}};
    offset_ += static_cast<std::uint64_t>(bytes);
  }
  // Writes a float vector (one dimension).
  void add_floats(const std::string& name, const float* data, std::int64_t n) { add(name, data, {n}, "float32"); }
  // Closes the file; throws if the data did not reach it.
  json finish() {
    out_.close();
    if (!out_) throw std::runtime_error("closing " + path_ + " failed");
    return arrays_;
  }

 private:
  std::ofstream out_;         // arrays.bin
  std::string path_;          // its path
  std::uint64_t offset_ = 0;  // bytes written so far
  json arrays_ = json::object();  // name -> {dtype, shape, offset}
};

// Adds n random transitions: states partly beyond the bounds, masks and lane changes both ways, costs,
// some terminal next states.
void feed(PasacAgent& agent, int n, lc::agent::Rng& rng) {
  const auto& low = agent.normalizer().low();
  const auto& high = agent.normalizer().high();
  const std::size_t dim = low.size();
  std::vector<double> s(dim), s2(dim);
  for (int i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < dim; ++k) {
      const double margin = 0.1 * (high[k] - low[k]);
      s[k] = rng.uniform(low[k] - margin, high[k] + margin);
      s2[k] = rng.uniform(low[k] - margin, high[k] + margin);
    }
    lc::agent::Transition t;
    t.state = s;
    t.next_state = s2;
    t.lane_change_allowed = rng.uniform01() < 0.5;
    t.next_lane_change_allowed = rng.uniform01() < 0.5;
    t.accel_mps2 = rng.uniform(-9.8, 5.0);
    t.lane_change = t.lane_change_allowed ? static_cast<int>(rng.below(2)) : 0;
    t.reward = rng.uniform(-1.0, 1.0);
    t.cost = rng.uniform01() < 0.25 ? 1.0 : 0.0;
    t.terminated = rng.uniform01() < 0.05;
    agent.observe(t);
  }
}

// The learner's configuration as the check reads it.
json config_json(const PasacConfig& c) {
  return {{"algorithm", lc::agent::algorithm_name(c.algorithm)},
          {"state_dim", c.state_dim},
          {"gamma", c.gamma},
          {"alpha", c.alpha},
          {"actor_lr", c.actor_lr},
          {"critic_lr", c.critic_lr},
          {"adam_beta1", c.adam_beta1},
          {"adam_beta2", c.adam_beta2},
          {"adam_eps", c.adam_eps},
          {"batch_size", c.batch_size},
          {"tau", c.tau},
          {"actor_sizes", c.actor_sizes()},
          {"critic_sizes", c.critic_sizes()},
          {"log_std_min", c.log_std_min},
          {"log_std_max", c.log_std_max},
          {"accel_scale", c.accel_scale},
          {"accel_bias", c.accel_bias},
          {"logprob_includes_scale", c.logprob_includes_scale},
          {"normalize_observations", c.normalize_observations},
          {"critic_action_scaled", c.critic_action_scaled},
          {"actor_sees_accel", c.actor_sees_accel},
          {"lane_change_head_loss", lc::agent::lane_change_head_loss_name(c.lane_change_head_loss)},
          {"pid",
           {{"kp", c.pid.kp},
            {"ki", c.pid.ki},
            {"kd", c.pid.kd},
            {"cost_limit", c.pid.cost_limit},
            {"lambda_init", c.pid.lambda_init},
            {"form", lc::agent::pid_form_name(c.pid.form)}}},
          {"seed", c.seed}};
}

// The PID Lagrangian's state.
json pid_json(const lc::agent::PidState& s) {
  return {{"integral", s.integral}, {"previous_jc", s.previous_jc}, {"lambda", s.lambda}, {"updates", s.updates}};
}

// Every network's parameters under prefix (e.g. "before.q1.params").
void add_networks(ArrayWriter& w, const std::string& prefix, const lc::agent::PasacLearner<float>& l) {
  const std::array<std::pair<const char*, const lc::agent::nn::Mlp<float>*>, 7> nets{
      {{"actor", &l.actor}, {"q1", &l.q1}, {"q2", &l.q2}, {"qc", &l.qc},
       {"q1_target", &l.q1_target}, {"q2_target", &l.q2_target}, {"qc_target", &l.qc_target}}};
  for (const auto& [name, net] : nets) w.add_floats(prefix + "." + name + ".params", net->params().data(), net->num_params());
}

// One update of an agent built from the command line, written to out_dir.
void run(const PasacConfig& config, int transitions, int warmup, const std::string& out_dir) {
  const std::vector<double> low{0, 0, 0, 0, 0, 0, 0, 0, 0, -9.8};  // the bridge's state_low / state_high
  const std::vector<double> high{16.67, 200, 16.67, 200, 16.67, 200, 16.67, 200, 16.67, 5.0};
  PasacAgent agent(config, low, high);
  lc::agent::Rng rng(config.seed * 31 + 5);
  feed(agent, transitions, rng);
  for (int i = 0; i < 4; ++i) agent.record_episode_cost(rng.uniform(0.0, 4.0));
  for (int i = 0; i < warmup; ++i) agent.update();

  std::filesystem::create_directories(out_dir);
  ArrayWriter w(out_dir + "/arrays.bin");
  const auto& l = agent.learner();
  json before = {{"pid", pid_json(agent.pid().state())},
                 {"lambda", agent.lambda()},
                 {"jc", agent.jc()},
                 {"jc_window", std::vector<double>(agent.jc_window().begin(), agent.jc_window().end())},
                 {"adam_steps",
                  {{"actor", l.actor_opt.step_count()}, {"q1", l.q1_opt.step_count()}, {"q2", l.q2_opt.step_count()},
                   {"qc", l.qc_opt.step_count()}}}};
  add_networks(w, "before", l);
  const std::array<std::pair<const char*, const lc::agent::nn::Adam<float>*>, 4> opts{
      {{"actor", &l.actor_opt}, {"q1", &l.q1_opt}, {"q2", &l.q2_opt}, {"qc", &l.qc_opt}}};
  for (const auto& [name, opt] : opts) {
    w.add_floats(std::string("before.") + name + ".adam_m", opt->first_moment().data(), opt->first_moment().size());
    w.add_floats(std::string("before.") + name + ".adam_v", opt->second_moment().data(), opt->second_moment().size());
  }

  const lc::agent::UpdateMetrics m = agent.update();

  // The sampled replay rows as stored (raw units), sample by sample.
  const auto& buffer = agent.buffer();
  const auto& indices = agent.last_indices();
  const int n = static_cast<int>(indices.size());
  const int sd = buffer.state_dim();
  std::vector<float> state(static_cast<std::size_t>(n * sd)), next_state(state.size()), accel(n), reward(n), cost(n);
  std::vector<std::uint8_t> flags(static_cast<std::size_t>(n) * 4);
  for (int j = 0; j < n; ++j) {
    const float* row = buffer.values() + indices[static_cast<std::size_t>(j)] * buffer.stride();
    for (int k = 0; k < sd; ++k) {
      state[static_cast<std::size_t>(j * sd + k)] = row[k];
      next_state[static_cast<std::size_t>(j * sd + k)] = row[sd + k];
    }
    accel[static_cast<std::size_t>(j)] = row[2 * sd];
    reward[static_cast<std::size_t>(j)] = row[2 * sd + 1];
    cost[static_cast<std::size_t>(j)] = row[2 * sd + 2];
    for (int k = 0; k < 4; ++k) flags[static_cast<std::size_t>(j * 4 + k)] = buffer.flags()[indices[static_cast<std::size_t>(j)] * 4 + k];
  }
  w.add("replay.indices", indices.data(), {n}, "int64");
  w.add("replay.state", state.data(), {n, sd}, "float32");
  w.add("replay.next_state", next_state.data(), {n, sd}, "float32");
  w.add_floats("replay.accel", accel.data(), n);
  w.add_floats("replay.reward", reward.data(), n);
  w.add_floats("replay.cost", cost.data(), n);
  w.add("replay.flags", flags.data(), {n, 4}, "uint8");  // a_d, terminated, allowed at s, allowed at s'
  // The batch the learner saw (columns are samples: memory is sample by sample) and its noise.
  const auto& batch = agent.last_batch();
  w.add("batch.state", batch.state.data(), {n, sd}, "float32");
  w.add("batch.next_state", batch.next_state.data(), {n, sd}, "float32");
  w.add_floats("noise.next", agent.last_next_noise().data(), n);
  w.add_floats("noise.current", agent.last_noise().data(), n);
  // The agent's own results of the step.
  w.add_floats("agent.target", l.critic_target().data(), n);
  w.add_floats("agent.cost_target", l.cost_target().data(), n);
  w.add_floats("grad.actor", l.actor_grad.data(), l.actor_grad.size());
  w.add_floats("grad.q1", l.q1_grad.data(), l.q1_grad.size());
  w.add_floats("grad.q2", l.q2_grad.data(), l.q2_grad.size());
  w.add_floats("grad.qc", l.qc_grad.data(), l.qc_grad.size());
  add_networks(w, "after", l);

  json after = {{"pid", pid_json(agent.pid().state())},
                {"lambda", m.lambda},
                {"jc", m.jc},
                {"grad_step", m.grad_step},
                {"critic",
                 {{"qf1_loss", m.critic.qf1_loss}, {"qf2_loss", m.critic.qf2_loss}, {"qc_loss", m.critic.qc_loss},
                  {"q1_mean", m.critic.q1_mean}, {"q2_mean", m.critic.q2_mean}, {"qc_mean", m.critic.qc_mean},
                  {"target_mean", m.critic.target_mean}}},
                {"actor",
                 {{"actor_loss", m.actor.actor_loss}, {"loss_r", m.actor.loss_r}, {"loss_c", m.actor.loss_c},
                  {"logp_c_mean", m.actor.logp_c_mean}, {"entropy_d_mean", m.actor.entropy_d_mean},
                  {"std_mean", m.actor.std_mean}}}};
  json manifest = {{"config", config_json(config)},
                   {"state_low", low},
                   {"state_high", high},
                   {"warmup_updates", warmup},
                   {"blas_core", lc::platform::blas_core_name()},
                   {"before", before},
                   {"after", after},
                   {"arrays", w.finish()}};
  std::ofstream out(out_dir + "/manifest.json", std::ios::trunc);
  out << manifest.dump(1) << '\n';
  out.close();
  if (!out) throw std::runtime_error("cannot write " + out_dir + "/manifest.json");
  std::printf("agent_step_dump: wrote %s (algorithm %s, batch %d, hidden %d, %d warm-up updates, blas_core=%s)\n",
              out_dir.c_str(), lc::agent::algorithm_name(config.algorithm).c_str(), config.batch_size,
              config.actor_hidden.front(), warmup, lc::platform::blas_core_name().c_str());
}

}  // namespace

int main(int argc, char** argv) {
  lc::platform::reexec_with_preferred_blas_core(argv, false);  // the kernels the agent program uses (LC_BLAS_CORE=keep: the machine's)
  CLI::App app{"Writes one PasacAgent::update() (weights, batch, noise, losses, gradients) for an independent check"};
  std::string out_dir, algorithm = "pasac_pidlag", pid_form = "positional";
  PasacConfig config;
  config.seed = 7;
  int hidden = 256, transitions = 2000, warmup = 3;
  bool critic_action_raw = false, actor_blind_accel = false, no_normalize = false, logprob_without_scale = false;
  bool forward_kl = false;
  config.pid.kp = 0.05;  // gains large enough that the step moves lambda visibly
  config.pid.ki = 0.01;
  config.pid.kd = 0.02;
  config.pid.cost_limit = 1.0;
  config.pid.lambda_init = 0.5;
  app.add_option("--out", out_dir, "folder to write manifest.json and arrays.bin into")->required();
  app.add_option("--seed", config.seed, "agent seed")->capture_default_str();
  app.add_option("--algorithm", algorithm, "pasac or pasac_pidlag")->capture_default_str();
  app.add_option("--batch", config.batch_size, "batch size")->capture_default_str()->check(CLI::Range(1, 1 << 20));
  app.add_option("--hidden", hidden, "width of both hidden layers of every network")->capture_default_str()->check(CLI::Range(1, 4096));
  app.add_option("--transitions", transitions, "random transitions in the replay buffer")->capture_default_str()->check(CLI::Range(1, 1 << 24));
  app.add_option("--warmup", warmup, "updates before the written one")->capture_default_str()->check(CLI::Range(0, 100000));
  app.add_option("--lambda-init", config.pid.lambda_init, "lambda before the first update")->capture_default_str();
  app.add_option("--log-std-max", config.log_std_max, "upper clamp of the log-std head")->capture_default_str();
  app.add_option("--pid-form", pid_form, "positional or incremental")->capture_default_str();
  app.add_flag("--critic-action-raw", critic_action_raw, "critics see a_c in m/s^2 instead of (a_c - b) / k");
  app.add_flag("--actor-blind-accel", actor_blind_accel, "the actor's a_ego input is held at 0");
  app.add_flag("--no-normalize", no_normalize, "states are not scaled");
  app.add_flag("--logprob-without-scale", logprob_without_scale, "log pi_c leaves out -log k");
  app.add_flag("--lane-change-forward-kl", forward_kl, "the lane-change logits minimise the forward KL (agent.lane_change_head_loss)");
  CLI11_PARSE(app, argc, argv);
  try {
    config.algorithm = lc::agent::parse_algorithm(algorithm);
    config.pid.form = lc::agent::parse_pid_form(pid_form);
    config.actor_hidden = {hidden, hidden};
    config.critic_hidden = {hidden, hidden};
    config.buffer_capacity = transitions;
    config.critic_action_scaled = !critic_action_raw;
    config.actor_sees_accel = !actor_blind_accel;
    config.normalize_observations = !no_normalize;
    config.logprob_includes_scale = !logprob_without_scale;
    if (forward_kl) config.lane_change_head_loss = lc::agent::LaneChangeHeadLoss::kForwardKl;
    if (transitions < config.batch_size)
      throw std::invalid_argument("--transitions (" + std::to_string(transitions) + ") must be at least --batch (" +
                                  std::to_string(config.batch_size) + ")");
    config.validate();
    run(config, transitions, warmup, out_dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "agent_step_dump: %s\n", e.what());
    return 1;
  }
  return 0;
}
