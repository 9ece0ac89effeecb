// Checkpoint files of PasacAgent (format: README.md, "Checkpoint format").
#include <cstring>

#include "pasac_agent.hpp"

namespace lc::agent {

namespace {
constexpr char kCheckpointMagic[9] = "LCPASACK";

void put_sizes(BinaryWriter& w, const std::vector<int>& sizes) {
  w.put(static_cast<std::uint32_t>(sizes.size()));
  for (int s : sizes) w.put(static_cast<std::int32_t>(s));
}

std::vector<int> get_sizes(BinaryReader& r, const char* what) {
  const auto n = r.get<std::uint32_t>(what);
  if (n > 64) throw CheckpointError(std::string("implausible layer count in ") + what);
  std::vector<int> sizes(n);
  for (auto& s : sizes) s = r.get<std::int32_t>(what);
  return sizes;
}

// The config echo: the learner's config with, where the file format has always kept them, the driving settings.
void put_config(BinaryWriter& w, const PasacConfig& c, const DrivingSettings& d) {
  w.put(static_cast<std::uint32_t>(c.algorithm));
  w.put(static_cast<std::int32_t>(c.state_dim));
  for (double x : {c.gamma, c.alpha, c.actor_lr, c.critic_lr, c.adam_beta1, c.adam_beta2, c.adam_eps}) w.put(x);
  w.put(static_cast<std::int32_t>(c.batch_size));
  w.put(static_cast<std::int64_t>(c.buffer_capacity));
  w.put(static_cast<std::int64_t>(c.learning_starts));
  w.put(c.tau);
  put_sizes(w, c.actor_hidden);
  put_sizes(w, c.critic_hidden);
  for (double x : {c.log_std_min, c.log_std_max, c.accel_scale, c.accel_bias}) w.put(x);
  w.put(static_cast<std::uint8_t>(c.logprob_includes_scale));
  w.put(static_cast<std::uint8_t>(c.normalize_observations));
  w.put(static_cast<std::uint8_t>(c.critic_action_scaled));
  for (double x : {c.pid.kp, c.pid.ki, c.pid.kd, c.pid.cost_limit, c.pid.lambda_init}) w.put(x);
  w.put(static_cast<std::uint32_t>(c.pid.form));
  w.put(static_cast<std::int32_t>(c.jc_window_episodes));
  w.put(c.seed);
  put_version2_fields(w, d.lane_change_shield, c.actor_sees_accel);
  put_version3_fields(w, d.ego_lane_change_mode);
  w.put(c.pid.delta_p_ema_alpha);
  w.put(c.pid.delta_d_ema_alpha);
  w.put(static_cast<std::int32_t>(c.pid.d_delay_updates));
  put_phase_input(w, c.phase_input);
  put_version5_fields(w, d.longitudinal_shield, d.accel_lag_alpha);
  w.put(static_cast<std::uint32_t>(c.lane_change_head_loss));
  w.put(c.action_smoothness_weight);
  w.put(c.pid.lambda_max);
  w.put(c.lag.lambda_lr);
  w.put(c.penalty.lambda);
}

// Reads the config echo put_config writes (fields a version lacks at their defaults) into c and d, and checks both.
void get_config(BinaryReader& r, std::uint32_t version, PasacConfig& c, DrivingSettings& d) {
  const auto algorithm = r.get<std::uint32_t>("algorithm");
  if (algorithm > 3 || (version < 8 && algorithm > 1))
    throw CheckpointError("unknown algorithm code " + std::to_string(algorithm) + " in a version-" +
                          std::to_string(version) + " checkpoint");
  c.algorithm = static_cast<Algorithm>(algorithm);
  c.state_dim = r.get<std::int32_t>("state_dim");
  for (double* x : {&c.gamma, &c.alpha, &c.actor_lr, &c.critic_lr, &c.adam_beta1, &c.adam_beta2, &c.adam_eps}) *x = r.get<double>("hyperparameter");
  c.batch_size = r.get<std::int32_t>("batch_size");
  c.buffer_capacity = r.get<std::int64_t>("buffer_capacity");
  c.learning_starts = r.get<std::int64_t>("learning_starts");
  c.tau = r.get<double>("tau");
  c.actor_hidden = get_sizes(r, "actor_hidden");
  c.critic_hidden = get_sizes(r, "critic_hidden");
  for (double* x : {&c.log_std_min, &c.log_std_max, &c.accel_scale, &c.accel_bias}) *x = r.get<double>("head constant");
  c.logprob_includes_scale = r.get<std::uint8_t>("logprob_includes_scale") != 0;
  c.normalize_observations = r.get<std::uint8_t>("normalize_observations") != 0;
  c.critic_action_scaled = r.get<std::uint8_t>("critic_action_scaled") != 0;
  for (double* x : {&c.pid.kp, &c.pid.ki, &c.pid.kd, &c.pid.cost_limit, &c.pid.lambda_init}) *x = r.get<double>("pid setting");
  const auto form = r.get<std::uint32_t>("pid_form");
  if (form > 1) throw CheckpointError("unknown pid_form code " + std::to_string(form));
  c.pid.form = static_cast<PidForm>(form);
  c.jc_window_episodes = r.get<std::int32_t>("jc_window_episodes");
  c.seed = r.get<std::uint64_t>("seed");
  if (version >= 2) get_version2_fields(r, d.lane_change_shield, c.actor_sees_accel);
  if (version >= 3) get_version3_fields(r, d.ego_lane_change_mode);
  if (version >= 4) {
    c.pid.delta_p_ema_alpha = r.get<double>("pid delta_p_ema_alpha");
    c.pid.delta_d_ema_alpha = r.get<double>("pid delta_d_ema_alpha");
    c.pid.d_delay_updates = r.get<std::int32_t>("pid d_delay_updates");
    c.phase_input = get_phase_input(r);
  }
  if (version >= 5) get_version5_fields(r, d.longitudinal_shield, d.accel_lag_alpha);
  if (version >= 6) {
    const auto loss = r.get<std::uint32_t>("lane_change_head_loss");
    if (loss > 1) throw CheckpointError("unknown lane_change_head_loss code " + std::to_string(loss));
    c.lane_change_head_loss = static_cast<LaneChangeHeadLoss>(loss);
  }
  if (version >= 7) c.action_smoothness_weight = r.get<double>("action_smoothness_weight");
  if (version >= 8) {
    c.pid.lambda_max = r.get<double>("pid lambda_max");
    c.lag.lambda_lr = r.get<double>("lag lambda_lr");
    c.penalty.lambda = r.get<double>("penalty lambda");
  }
  try {
    c.validate();
    d.validate();
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(std::string("stored config is invalid: ") + e.what());
  }
}

void put_net(BinaryWriter& w, const nn::Mlp<float>& net) {
  put_sizes(w, net.sizes());
  w.put(static_cast<std::uint64_t>(net.num_params()));
  w.put_array(net.params().data(), static_cast<std::size_t>(net.num_params()));
}

void get_net(BinaryReader& r, nn::Mlp<float>& net, const char* name) {
  const auto sizes = get_sizes(r, name);
  if (sizes != net.sizes()) throw CheckpointError(std::string("shape of ") + name + " does not match the agent's");
  const auto n = r.get<std::uint64_t>(name);
  if (n != static_cast<std::uint64_t>(net.num_params()))
    throw CheckpointError(std::string("parameter count of ") + name + " does not match its shape");
  r.get_array(net.params().data(), n, name);
}

void put_adam(BinaryWriter& w, const nn::Adam<float>& opt) {
  w.put(opt.step_count());
  w.put(static_cast<std::uint64_t>(opt.first_moment().size()));
  w.put_array(opt.first_moment().data(), static_cast<std::size_t>(opt.first_moment().size()));
  w.put_array(opt.second_moment().data(), static_cast<std::size_t>(opt.second_moment().size()));
}

void get_adam(BinaryReader& r, nn::Adam<float>& opt, const char* name) {
  opt.set_step_count(r.get<std::uint64_t>(name));
  const auto n = r.get<std::uint64_t>(name);
  if (n != static_cast<std::uint64_t>(opt.first_moment().size()))
    throw CheckpointError(std::string("Adam state size of ") + name + " does not match");
  r.get_array(opt.first_moment().data(), n, name);
  r.get_array(opt.second_moment().data(), n, name);
}

void put_rng(BinaryWriter& w, const Rng& rng) { w.put_array(rng.state().data(), 4); }

void get_rng(BinaryReader& r, Rng& rng, const char* name) {
  Rng::State s;
  r.get_array(s.data(), 4, name);
  rng.set_state(s);
}

// Reads the config and the scaling bounds at the start of a payload.
struct Header {
  PasacConfig config;              // the learner's config
  DrivingSettings driving;         // the shields, lane-change mode and lag it was trained with
  std::vector<double> low, high;   // the scaling bounds, state_dim each
};

Header get_header(BinaryReader& r, std::uint32_t version) {
  Header h;
  get_config(r, version, h.config, h.driving);
  const auto n = r.get<std::uint32_t>("normalizer size");
  if (n != static_cast<std::uint32_t>(h.config.state_dim))
    throw CheckpointError("normalizer size " + std::to_string(n) + " does not match state_dim " + std::to_string(h.config.state_dim));
  h.low.resize(n);
  h.high.resize(n);
  r.get_array(h.low.data(), n, "state_low");
  r.get_array(h.high.data(), n, "state_high");
  return h;
}

// The header of the checkpoint at path; errors name the file.
Header header_of(BinaryReader& r, const std::string& path, std::uint32_t version) {
  try {
    return get_header(r, version);
  } catch (const CheckpointError& e) {
    throw CheckpointError(path + ": " + e.what());
  }
}
}  // namespace

void PasacAgent::write_state(BinaryWriter& w, bool include_buffer) const {
  put_config(w, config_, driving_);
  w.put(static_cast<std::uint32_t>(normalizer_.size()));
  w.put_array(normalizer_.low().data(), normalizer_.size());
  w.put_array(normalizer_.high().data(), normalizer_.size());
  const auto& L = learner_;
  for (const auto* net : {&L.actor, &L.q1, &L.q2, &L.qc, &L.q1_target, &L.q2_target, &L.qc_target}) put_net(w, *net);
  for (const auto* opt : {&L.actor_opt, &L.q1_opt, &L.q2_opt, &L.qc_opt}) put_adam(w, *opt);
  const PidState& pid = pid_.state();
  w.put(pid.integral);
  w.put(pid.previous_jc);
  w.put(pid.lambda);
  w.put(pid.updates);
  w.put(pid.p_ema);
  w.put(static_cast<std::uint32_t>(pid.d_history.size()));
  for (double x : pid.d_history) w.put(x);
  const LagrangeState& lag = lagrange_.state();
  w.put(lag.lambda);
  w.put(lag.first_moment);
  w.put(lag.second_moment);
  w.put(lag.steps);
  w.put(static_cast<std::uint32_t>(jc_window_.size()));
  for (double x : jc_window_) w.put(x);
  w.put(env_steps_);
  w.put(grad_steps_);
  w.put(episodes_);
  put_rng(w, noise_rng_);
  put_rng(w, act_rng_);
  put_rng(w, buffer_.rng());
  w.put(static_cast<std::uint8_t>(include_buffer));
  if (include_buffer) {
    const std::int64_t stride = 2 * static_cast<std::int64_t>(config_.state_dim) + 3;
    w.put(buffer_.size());
    w.put(buffer_.next_index());
    w.put(buffer_.total_added());
    w.reserve(static_cast<std::size_t>(buffer_.size() * (stride * 4 + 4)));
    w.put_array(buffer_.values(), static_cast<std::size_t>(buffer_.size() * stride));
    w.put_array(buffer_.flags(), static_cast<std::size_t>(buffer_.size() * 4));
  }
}

void PasacAgent::read_state(BinaryReader& r, const std::string& path, std::uint32_t version) {
  auto& L = learner_;
  get_net(r, L.actor, "actor");
  get_net(r, L.q1, "q1");
  get_net(r, L.q2, "q2");
  get_net(r, L.qc, "qc");
  get_net(r, L.q1_target, "q1_target");
  get_net(r, L.q2_target, "q2_target");
  get_net(r, L.qc_target, "qc_target");
  get_adam(r, L.actor_opt, "actor Adam");
  get_adam(r, L.q1_opt, "q1 Adam");
  get_adam(r, L.q2_opt, "q2 Adam");
  get_adam(r, L.qc_opt, "qc Adam");
  PidState pid;
  pid.integral = r.get<double>("pid integral");
  pid.previous_jc = r.get<double>("pid previous Jc");
  pid.lambda = r.get<double>("pid lambda");
  pid.updates = r.get<std::uint64_t>("pid updates");
  if (version >= 4) {
    pid.p_ema = r.get<double>("pid p_ema");
    const auto held = r.get<std::uint32_t>("pid D history size");
    if (held >= static_cast<std::uint32_t>(config_.pid.d_delay_updates))
      throw CheckpointError(path + ": PID D history holds " + std::to_string(held) +
                            " values, more than pid.d_delay_updates - 1 = " + std::to_string(config_.pid.d_delay_updates - 1));
    for (std::uint32_t i = 0; i < held; ++i) pid.d_history.push_back(r.get<double>("pid D history"));
  } else if (pid.updates > 0) {
    pid.p_ema = pid.previous_jc - config_.pid.cost_limit;  // the error of the last update: p before smoothing existed
  }
  LagrangeState lag;  // before version 8 (no Lag runs): the fresh state
  lag.lambda = config_.pid.lambda_init;
  if (version >= 8) {
    lag.lambda = r.get<double>("lag lambda");
    lag.first_moment = r.get<double>("lag Adam first moment");
    lag.second_moment = r.get<double>("lag Adam second moment");
    lag.steps = r.get<std::uint64_t>("lag Adam steps");
  }
  try {
    pid_.set_state(pid);
    lagrange_.set_state(lag);
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(path + ": " + e.what());
  }
  const auto window = r.get<std::uint32_t>("Jc window size");
  if (window > static_cast<std::uint32_t>(config_.jc_window_episodes))
    throw CheckpointError(path + ": Jc window holds " + std::to_string(window) + " episodes, more than jc_window_episodes");
  jc_window_.clear();
  for (std::uint32_t i = 0; i < window; ++i) jc_window_.push_back(r.get<double>("Jc window"));
  env_steps_ = r.get<std::uint64_t>("env_steps");
  grad_steps_ = r.get<std::uint64_t>("grad_steps");
  episodes_ = r.get<std::uint64_t>("episodes");
  get_rng(r, noise_rng_, "noise RNG");
  get_rng(r, act_rng_, "act RNG");
  get_rng(r, buffer_.rng(), "replay RNG");
  const bool has_buffer = r.get<std::uint8_t>("buffer flag") != 0;
  if (has_buffer) {
    const auto size = r.get<std::int64_t>("buffer size");
    const auto next = r.get<std::int64_t>("buffer next index");
    const auto total = r.get<std::uint64_t>("buffer total added");
    if (size < 0 || size > buffer_.capacity())
      throw CheckpointError(path + ": buffer size " + std::to_string(size) + " exceeds capacity " + std::to_string(buffer_.capacity()));
    const std::int64_t stride = 2 * static_cast<std::int64_t>(config_.state_dim) + 3;
    std::vector<float> values(static_cast<std::size_t>(size * stride));
    std::vector<std::uint8_t> flags(static_cast<std::size_t>(size * 4));
    r.get_array(values.data(), values.size(), "buffer values");
    r.get_array(flags.data(), flags.size(), "buffer flags");
    try {
      buffer_.restore(size, next, total, values.data(), flags.data());
    } catch (const std::invalid_argument& e) {
      throw CheckpointError(path + ": " + e.what());
    }
  }
  if (r.remaining() != 0) throw CheckpointError(path + ": " + std::to_string(r.remaining()) + " unread payload bytes");
}

void PasacAgent::save_checkpoint(const std::string& path, bool include_buffer) const {
  write_checkpoint_file(path, checkpoint_payload(include_buffer));
}

std::string PasacAgent::checkpoint_payload(bool include_buffer, std::string reuse) const {
  BinaryWriter w(std::move(reuse));
  write_state(w, include_buffer);
  return w.take_bytes();
}

void PasacAgent::write_checkpoint_file(const std::string& path, const std::string& payload) {
  write_container_atomic(path, kCheckpointMagic, kCheckpointVersion, payload);
}

std::unique_ptr<PasacAgent> PasacAgent::load_checkpoint(const std::string& path) {
  std::uint32_t version = 0;
  const std::string payload = read_container(path, kCheckpointMagic, 1, kCheckpointVersion, version);
  BinaryReader r(payload);
  const Header header = header_of(r, path, version);
  auto agent = std::make_unique<PasacAgent>(header.config, header.low, header.high, header.driving);
  agent->read_state_of(r, path, version);
  return agent;
}

void PasacAgent::restore_checkpoint(const std::string& path) {
  std::uint32_t version = 0;
  const std::string payload = read_container(path, kCheckpointMagic, 1, kCheckpointVersion, version);
  BinaryReader r(payload);
  const Header header = header_of(r, path, version);
  const PasacConfig& c = header.config;
  if (c.algorithm != config_.algorithm)
    throw CheckpointError(path + ": algorithm " + algorithm_name(c.algorithm) + " does not match this agent's " +
                          algorithm_name(config_.algorithm));
  if (c.state_dim != config_.state_dim)
    throw CheckpointError(path + ": state_dim " + std::to_string(c.state_dim) + " does not match this agent's " +
                          std::to_string(config_.state_dim));
  if (c.actor_hidden != config_.actor_hidden || c.critic_hidden != config_.critic_hidden)
    throw CheckpointError(path + ": hidden layer sizes do not match this agent's");
  if (c.buffer_capacity != config_.buffer_capacity)
    throw CheckpointError(path + ": buffer_capacity " + std::to_string(c.buffer_capacity) + " does not match this agent's " +
                          std::to_string(config_.buffer_capacity));
  if (c.jc_window_episodes != config_.jc_window_episodes)
    throw CheckpointError(path + ": jc_window_episodes does not match this agent's");
  const DrivingSettings& d = header.driving;
  if (d.ego_lane_change_mode != driving_.ego_lane_change_mode)
    throw CheckpointError(path + ": ego_lane_change_mode " + std::to_string(d.ego_lane_change_mode) +
                          " does not match this agent's " + std::to_string(driving_.ego_lane_change_mode) +
                          " (env.ego_lane_change_mode of the run)");
  if (d.accel_lag_alpha != driving_.accel_lag_alpha)
    throw CheckpointError(path + ": accel_lag_alpha " + std::to_string(d.accel_lag_alpha) + " does not match this agent's " +
                          std::to_string(driving_.accel_lag_alpha) + " (env.accel_lag_alpha of the run)");
  const LongitudinalShieldSettings& ls = d.longitudinal_shield;
  if (ls.enabled != driving_.longitudinal_shield.enabled ||
      (ls.enabled && (ls.min_gap_m != driving_.longitudinal_shield.min_gap_m ||
                      ls.brake_mps2 != driving_.longitudinal_shield.brake_mps2)))
    throw CheckpointError(path + ": the longitudinal shield of the checkpoint does not match this agent's "
                          "(shield.longitudinal* of the run)");
  if (c.phase_input != config_.phase_input)
    throw CheckpointError(path + ": phase_input " + phase_input_name(c.phase_input) + " does not match this agent's " +
                          phase_input_name(config_.phase_input) + " (agent.phase_input of the run)");
  read_state_of(r, path, version);
}

void PasacAgent::read_state_of(BinaryReader& r, const std::string& path, std::uint32_t version) {
  try {
    read_state(r, path, version);
  } catch (const CheckpointError& e) {
    throw CheckpointError(std::string(e.what()).rfind(path, 0) == 0 ? e.what() : path + ": " + e.what());
  }
}

}  // namespace lc::agent
