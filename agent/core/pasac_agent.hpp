// PasacAgent: the learner of the `agent` process. Owns the networks (PasacLearner<float>), the replay
// buffer, the observation scaling, the Lagrange multiplier (PID or gradient ascent) with its Jc window, the RNGs
// and step counters,
// and reads/writes checkpoints and exported policies. Not thread-safe: act from another thread through
// a Policy copy refreshed with copy_policy_to().
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "binary_io.hpp"
#include "hybrid_policy.hpp"
#include "lagrange_multiplier.hpp"
#include "obs_normalizer.hpp"
#include "pasac_config.hpp"
#include "pasac_learner.hpp"
#include "pid_lagrangian.hpp"
#include "policy.hpp"
#include "replay_buffer.hpp"
#include "rng.hpp"

namespace lc::agent {

// What one gradient step reports.
struct UpdateMetrics {
  CriticStats critic;            // losses/qf1, qf2, qc and Q means
  ActorStats actor;              // losses/actor, L_r, L_c, log pi_c and discrete entropy
  double lambda = 0.0;           // Lagrange multiplier after the step (0 for PASAC)
  double jc = 0.0;               // Jc used for the lambda update (mean cost of the window)
  std::uint64_t grad_step = 0;   // gradient steps taken, including this one
};

class PasacAgent {
 public:
  // Version of the checkpoint file format.
  static constexpr std::uint32_t kCheckpointVersion = 8;  // 2 adds the lane-change shield, 3 the ego's
                                                          // lane-change mode, 4 the PID smoothing and the
                                                          // phase input, 5 the longitudinal shield and the
                                                          // actuator lag, 6 the lane-change head's loss,
                                                          // 7 the action smoothness weight, 8 lambda_max, the
                                                          // Lag and Penalty settings and the Lag state;
                                                          // 1 to 7 still load

  // A fresh agent; state_low/high (state_dim each) are the env spec's bounds used for scaling; driving: the shields,
  // lane-change mode and lag it is trained with, which its checkpoints echo and its exported policies keep.
  // Throws std::invalid_argument on a bad config, bounds or driving settings.
  PasacAgent(const PasacConfig& config, std::vector<double> state_low, std::vector<double> state_high,
             const DrivingSettings& driving = {});

  // Action from the current actor for a raw state (stochastic unless deterministic), using the act RNG;
  // steps_to_decision (env steps to the next decision step, 0 on one) feeds the phase input if configured.
  HybridAction act(std::span<const double> raw_state, bool lane_change_allowed, bool deterministic,
                   int steps_to_decision = 0);
  // Uniform random action (before learning starts): a_c ~ U[b - k, b + k], a_d ~ U{0,1} when allowed.
  HybridAction random_action(bool lane_change_allowed);
  // Stores a transition in the replay buffer and counts an env step.
  void observe(const Transition& transition);
  // True once the buffer holds at least one batch.
  bool can_update() const { return buffer_.size() >= config_.batch_size; }
  // One gradient step: critics, actor, targets, then lambda (PIDLag and Lag, once an episode has finished).
  UpdateMetrics update();
  // Adds a finished episode's undiscounted cost to the Jc window (last jc_window_episodes episodes).
  void record_episode_cost(double episode_cost);

  // Mean of the Jc window (0 while empty).
  double jc() const;
  // Last episode costs, oldest first.
  const std::deque<double>& jc_window() const { return jc_window_; }
  // Current Lagrange multiplier: the PID's (PIDLag), the gradient-ascent one's (Lag), penalty.lambda (Penalty),
  // 0 (PASAC).
  double lambda() const;
  // PID Lagrangian (state for logging; moves only for PIDLag).
  const PidLagrangian& pid() const { return pid_; }
  // Gradient-ascent multiplier (state for logging; moves only for Lag).
  const LagrangeMultiplier& lagrange() const { return lagrange_; }

  // Writes a checkpoint (format in README) atomically; the replay buffer too if include_buffer.
  void save_checkpoint(const std::string& path, bool include_buffer) const;
  // The payload save_checkpoint would write (serialised in memory; the slow part, writing, can run elsewhere).
  // reuse: a spent payload whose storage is written over (no page faults for a large buffer).
  std::string checkpoint_payload(bool include_buffer, std::string reuse = {}) const;
  // Writes a payload of checkpoint_payload() as a checkpoint file, atomically (tmp, fsync, rename).
  static void write_checkpoint_file(const std::string& path, const std::string& payload);
  // Builds an agent from a checkpoint (its own config); throws CheckpointError saying why a file is refused.
  static std::unique_ptr<PasacAgent> load_checkpoint(const std::string& path);
  // Restores a checkpoint into this agent; refuses (CheckpointError) a different algorithm, shape, state size,
  // ego lane-change mode, actuator lag, longitudinal shield or phase input.
  void restore_checkpoint(const std::string& path);
  // Writes the actor and the scaling as a policy file for Policy::load.
  void export_policy(const std::string& path) const;
  // A Policy with a copy of the current actor.
  Policy make_policy() const;
  // Refreshes a Policy made by make_policy() with the current actor (one memcpy, no allocation).
  void copy_policy_to(Policy& policy) const;

  // Configuration.
  const PasacConfig& config() const { return config_; }
  // The shields, lane-change mode and lag it is trained with (not read by the learner; kept with its files).
  const DrivingSettings& driving() const { return driving_; }
  // Networks, gradients and optimisers.
  PasacLearner<float>& learner() { return learner_; }
  const PasacLearner<float>& learner() const { return learner_; }
  // Replay buffer.
  ReplayBuffer& buffer() { return buffer_; }
  const ReplayBuffer& buffer() const { return buffer_; }
  // Observation scaling.
  const ObsNormalizer& normalizer() const { return normalizer_; }
  // Env steps observed.
  std::uint64_t env_steps() const { return env_steps_; }
  // Gradient steps taken.
  std::uint64_t grad_steps() const { return grad_steps_; }
  // Episodes recorded with record_episode_cost.
  std::uint64_t episodes() const { return episodes_; }
  // Minibatch of the last update() (scaled states), for checks against other implementations.
  const Batch<float>& last_batch() const { return batch_; }
  // Replay slots of the last update()'s minibatch.
  const std::vector<std::int64_t>& last_indices() const { return indices_; }
  // Standard normal noise of a_c ~ pi(.|s) in the last update(), (1 x batch).
  const nn::RowArray<float>& last_noise() const { return noise_; }
  // Standard normal noise of a'_c ~ pi(.|s') in the last update(), (1 x batch).
  const nn::RowArray<float>& last_next_noise() const { return next_noise_; }

 private:
  void write_state(BinaryWriter& w, bool include_buffer) const;
  void read_state(BinaryReader& r, const std::string& path, std::uint32_t version);
  // read_state with every error prefixed by the file's path.
  void read_state_of(BinaryReader& r, const std::string& path, std::uint32_t version);

  PasacConfig config_;                 // settings
  DrivingSettings driving_;            // what its policy drives with besides the actor
  ObsNormalizer normalizer_;           // raw -> scaled state
  Rng init_rng_;                       // network initialisation (used once)
  PasacLearner<float> learner_;        // networks and the gradient step
  ReplayBuffer buffer_;                // transitions
  PidLagrangian pid_;                  // lambda (PIDLag)
  LagrangeMultiplier lagrange_;        // lambda (Lag)
  std::deque<double> jc_window_;       // last episode costs, oldest first
  Rng noise_rng_;                      // reparameterisation noise of the gradient steps
  Rng act_rng_;                        // action sampling and random actions
  Batch<float> batch_;                 // sampled minibatch
  std::vector<std::int64_t> indices_;  // sampled slots
  nn::RowArray<float> noise_;          // noise at s, (1 x batch)
  nn::RowArray<float> next_noise_;     // noise at s', (1 x batch)
  nn::MlpWorkspace<float> act_ws_;     // one-column actor activations
  nn::Matrix<float> act_input_;        // scaled state and phase input, (input_dim x 1)
  std::uint64_t env_steps_ = 0;        // observe() calls
  std::uint64_t grad_steps_ = 0;       // update() calls
  std::uint64_t episodes_ = 0;         // record_episode_cost() calls
};

}  // namespace lc::agent
