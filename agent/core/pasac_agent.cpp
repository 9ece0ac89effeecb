#include "pasac_agent.hpp"

#include <cmath>
#include <numeric>
#include <stdexcept>

namespace lc::agent {

namespace {
// Independent streams derived from the one configured seed.
constexpr std::uint64_t kInitStream = 0x1A17ULL;
constexpr std::uint64_t kNoiseStream = 0x401CEULL;
constexpr std::uint64_t kActStream = 0xAC7ULL;
constexpr std::uint64_t kReplayStream = 0x5E11ULL;

std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) { return seed * 0x9E3779B97F4A7C15ULL ^ stream; }

const PasacConfig& validated(const PasacConfig& config) {
  config.validate();
  return config;
}

const DrivingSettings& validated(const DrivingSettings& driving) {
  driving.validate();
  return driving;
}
}  // namespace

PasacAgent::PasacAgent(const PasacConfig& config, std::vector<double> state_low, std::vector<double> state_high,
                       const DrivingSettings& driving)
    : config_(validated(config)),
      driving_(validated(driving)),
      normalizer_(std::move(state_low), std::move(state_high), config.normalize_observations),
      init_rng_(stream_seed(config.seed, kInitStream)),
      learner_(config, init_rng_),
      buffer_(config.buffer_capacity, config.state_dim, stream_seed(config.seed, kReplayStream)),
      pid_(config.pid),
      lagrange_(LagrangeSettings::of(config)),
      noise_rng_(stream_seed(config.seed, kNoiseStream)),
      act_rng_(stream_seed(config.seed, kActStream)) {
  if (normalizer_.size() != static_cast<std::size_t>(config.state_dim))
    throw std::invalid_argument("PasacAgent: state bounds have " + std::to_string(normalizer_.size()) +
                                " entries, state_dim is " + std::to_string(config.state_dim));
  batch_.resize(config.input_dim(), config.batch_size);
  indices_.resize(static_cast<std::size_t>(config.batch_size));
  noise_.resize(config.batch_size);
  next_noise_.resize(config.batch_size);
  act_ws_.resize(learner_.actor.sizes(), 1);
  act_input_.resize(config.input_dim(), 1);
}

HybridAction PasacAgent::act(std::span<const double> raw_state, bool lane_change_allowed, bool deterministic,
                             int steps_to_decision) {
  return act_with_actor(learner_.actor, act_ws_, act_input_, normalizer_, learner_.heads(), raw_state,
                        lane_change_allowed, deterministic, act_rng_, steps_to_decision);
}

HybridAction PasacAgent::random_action(bool lane_change_allowed) {
  HybridAction action;
  action.accel_mps2 = act_rng_.uniform(config_.accel_bias - config_.accel_scale, config_.accel_bias + config_.accel_scale);
  const auto draw = act_rng_.below(2);
  action.lane_change = lane_change_allowed ? static_cast<int>(draw) : 0;
  return action;
}

void PasacAgent::observe(const Transition& transition) {
  buffer_.add(transition);
  ++env_steps_;
}

UpdateMetrics PasacAgent::update() {
  if (!can_update())
    throw std::logic_error("PasacAgent::update: the buffer holds " + std::to_string(buffer_.size()) +
                           " transitions, fewer than one batch (" + std::to_string(config_.batch_size) + ")");
  buffer_.sample_indices(config_.batch_size, indices_);
  buffer_.gather(indices_, normalizer_, batch_, config_.phase_input);
  noise_rng_.fill_normal(next_noise_.data(), next_noise_.size());
  noise_rng_.fill_normal(noise_.data(), noise_.size());
  UpdateMetrics metrics;
  metrics.critic = learner_.critic_step(batch_, next_noise_);  // critics stepped, their targets averaged
  metrics.actor = learner_.compute_actor_grads(batch_, noise_, lambda());
  learner_.step_actor();
  if (!jc_window_.empty()) {
    if (config_.algorithm == Algorithm::kPasacPidLag) pid_.update(jc());
    if (config_.algorithm == Algorithm::kPasacLag) lagrange_.update(jc());
  }
  ++grad_steps_;
  metrics.lambda = lambda();
  metrics.jc = jc();
  metrics.grad_step = grad_steps_;
  return metrics;
}

void PasacAgent::record_episode_cost(double episode_cost) {
  if (!std::isfinite(episode_cost))
    throw std::invalid_argument("PasacAgent::record_episode_cost: episode cost is not finite");
  jc_window_.push_back(episode_cost);
  while (jc_window_.size() > static_cast<std::size_t>(config_.jc_window_episodes)) jc_window_.pop_front();
  ++episodes_;
}

double PasacAgent::lambda() const {
  switch (config_.algorithm) {
    case Algorithm::kPasac: return 0.0;
    case Algorithm::kPasacPidLag: return pid_.lambda();
    case Algorithm::kPasacLag: return lagrange_.lambda();
    case Algorithm::kPasacPenalty: return config_.penalty.lambda;
  }
  return 0.0;
}

double PasacAgent::jc() const {
  if (jc_window_.empty()) return 0.0;
  return std::accumulate(jc_window_.begin(), jc_window_.end(), 0.0) / static_cast<double>(jc_window_.size());
}

void PasacAgent::export_policy(const std::string& path) const { make_policy().save(path); }

Policy PasacAgent::make_policy() const {
  return Policy(learner_.actor, normalizer_, learner_.heads(), driving_);
}

void PasacAgent::copy_policy_to(Policy& policy) const { policy.set_actor_params(learner_.actor.params()); }

}  // namespace lc::agent
