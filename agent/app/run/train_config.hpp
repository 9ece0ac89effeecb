// The agent program's configuration: every key of a TOML config file, its unit, default and meaning,
// declared once (train_config.cpp) and used to read files, apply `--set` overrides and write the
// resolved config into a run folder. Each TOML table has one owner, the struct of TrainConfig named after it
// ([pid], [lag] and [penalty] are the learner's PidConfig, LagConfig and PenaltyConfig inside [agent]'s PasacConfig);
// keys that moved to another table still read under their old names (key_aliases()).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "driving_settings.hpp"
#include "pasac_config.hpp"

namespace lc::app {

// Whether the training reward includes r_collision (env.reward_collision).
enum class RewardCollision {
  kAuto,     // "auto": PASAC yes, the cost algorithms (PASAC-PIDLag, -Lag, -Penalty) no, as the paper
  kInclude,  // "include": always
  kExclude,  // "exclude": never
};
// Parses "auto" / "include" / "exclude"; throws std::invalid_argument naming the value.
RewardCollision parse_reward_collision(const std::string& name);
// "auto", "include" or "exclude".
std::string reward_collision_name(RewardCollision mode);

// The [env] table: the episodes the agent trains in (sent with every reset; the lane-change mode and the lag also
// with evaluation's, from the policy) and the training reward and cost it learns from.
struct EnvSettings {
  double density_veh_per_km = 15.0;    // training density, veh/km (per lane if density_per_lane)
  bool density_per_lane = true;        // density counts vehicles per lane (false: both lanes together)
  double density_spread_veh_per_km = 0.0;  // each training episode's density uniform in density +- this, veh/km
                                           // (training_density.hpp; 0: every episode at density, the paper)
  double time_limit_s = 200.0;         // episode truncated after this much sim time, s
  int ego_lane_change_mode = 0;        // SUMO lane-change mode of the agent's ego, in [0, 4095] (0: every commanded
                                       // change executed); kept with checkpoints and the exported policy
  double accel_lag_alpha = agent::kNoAccelLag;  // actuator lag of the agent's ego, in (0, 1] (1: none, the paper);
                                                // kept with checkpoints and the exported policy
  double jerk_weight = 0.005;          // r_jerk = -jerk_weight |a_t - a_{t-1}|, per m/s^2, >= 0 (0.005: the paper)
  RewardCollision reward_collision = RewardCollision::kAuto;  // r_collision in the training reward
  double collision_cost = 0.0;         // added to the cost of the step the ego collides on, in the transitions
                                       // and in the episode cost the PID sees, cost units >= 0 (0: the paper)
  bool collision_violates_limit = false;  // the step the ego collides on costs at least pid.cost_limit (d), so no
                                          // crash is cheaper than an episode within the limit (false: the paper)
  bool cut_in_cost = false;            // an executed lane change into a target-lane gap with 0 < TTC < the env's
                                       // TTC threshold, or a gap <= 0, costs at least 1 (false: the paper)
};

// What the replay stores for a step the longitudinal shield capped (shield.longitudinal_replay).
enum class ShieldReplay {
  kExecuted,  // "executed": the capped command, the one the bridge got
  kProposed,  // "proposed": the policy's own, as if the shield were part of the environment
};
// Parses "executed" / "proposed"; throws std::invalid_argument naming the value.
ShieldReplay parse_shield_replay(const std::string& name);
// "executed" or "proposed".
std::string shield_replay_name(ShieldReplay replay);

// The shields a policy trains with ([shield]; not the paper) and how training learns from the longitudinal one's caps.
// Both shields apply in training and evaluation and are kept with checkpoints and the exported policy; the replay and
// the penalty are training only, so neither checkpoints nor policies carry them.
struct ShieldConfig {
  agent::ShieldSettings lane_change;               // lane_change, lane_change_min_gap_m, lane_change_min_ttc_s
  agent::LongitudinalShieldSettings longitudinal;  // longitudinal, longitudinal_gap_m, longitudinal_brake_mps2
  ShieldReplay longitudinal_replay = ShieldReplay::kExecuted;  // acceleration stored for a capped step
  double longitudinal_penalty = 0.0;  // training reward minus this x (proposed - capped command) on a capped step,
                                      // per m/s^2 >= 0 (needs longitudinal_replay "proposed")
};

// Trainer settings.
struct TrainSettings {
  std::int64_t total_steps = 400000;      // environment steps to train for
  std::uint64_t seed = 1;                 // run seed: networks, noise, replay and episode seeds
  double updates_per_step = 1.0;          // gradient steps per environment step (after learning_starts)
  std::int64_t log_every_steps = 1000;    // a progress.csv row (and a progress line) every this many steps
  std::int64_t checkpoint_every_steps = 50000;  // a checkpoint every this many steps (0: only at the end)
  bool checkpoint_buffer = true;          // checkpoints hold the replay buffer too (resume exactly; <= 96 MB)
  bool overlap = true;                    // step the environment while the gradient step runs (2 threads)
};

// How the trainer and the evaluator treat their bridges' failures.
struct ConnectionSettings {
  double reply_timeout_s = 120.0;      // the longest any reply may take: a bound on the two below (the one
                                       // timeout of older configs, read as before), s
  double step_timeout_s = 10.0;        // a bridge that has not answered a step (or hello, spec, close) after
                                       // this long is taken as failed (a step takes milliseconds), s
  double reset_timeout_s = 120.0;      // the same for a reset, which may wait for a restarted SUMO and load
                                       // it (longer than the bridge's --sumo-reconnect-timeout-s, 60 s), s
  double unreachable_limit_s = 300.0;  // a bridge failing to serve for this long ends the run (with a
                                       // checkpoint and the bridge's name), s
  double retry_initial_s = 0.5;        // first wait before reconnecting to a failed bridge, s (doubles)
  double retry_max_s = 10.0;           // longest wait between reconnection attempts, s
  // The wait for a step's reply, s: step_timeout_s within reply_timeout_s.
  double step_wait_s() const { return step_timeout_s < reply_timeout_s ? step_timeout_s : reply_timeout_s; }
  // The wait for a reset's reply, s: reset_timeout_s within reply_timeout_s.
  double reset_wait_s() const { return reset_timeout_s < reply_timeout_s ? reset_timeout_s : reply_timeout_s; }
};

// Which longitudinal shield a policy is evaluated with (eval.longitudinal_shield).
enum class EvalLongitudinalShield {
  kPolicy,  // "policy": the one it was trained with, none if it had none
  kOn,      // "on": its own, and the config's (shield.longitudinal_gap_m, _brake_mps2) if it had none
  kOff,     // "off": none, even if it was trained with one (the learned actor alone)
};
// The key's value "policy", "on" or "off"; the booleans of older configs still read (false: policy, true: on).
// Throws std::invalid_argument naming the accepted values.
EvalLongitudinalShield parse_eval_longitudinal_shield(const std::string& text);
// The key's value for a mode: "policy", "on" or "off".
std::string eval_longitudinal_shield_name(EvalLongitudinalShield mode);

// Evaluator settings.
struct EvalSettings {
  std::int64_t episodes = 400;                    // episodes per density and controller
  std::vector<double> densities{10.0, 15.0, 18.0};  // densities to evaluate, veh/km
  std::uint64_t seed_base = 1000000000000ULL;     // evaluation episode j uses seed seed_base + j
  std::int64_t trace_episodes = 20;               // per-step traces kept for the first this many episodes
  bool trace_collisions = true;                   // also keep the trace of every episode that ends in a collision
  double jerk_weight = 0.005;                     // r_jerk weight of the reported reward, for every controller,
                                                  // per m/s^2 (0.005: the paper's reward, whatever training used)
  bool lane_change_shield = false;                // also shield policies trained without the shield (a study,
                                                  // not the paper: driving/lane_change_shield.hpp)
  EvalLongitudinalShield longitudinal_shield = EvalLongitudinalShield::kPolicy;  // which longitudinal shield
                                                  // each policy acts with (driving/eval_shields.hpp)
};

// Everything `agent train` and `agent eval` read.
struct TrainConfig {
  agent::PasacConfig agent;  // the learner: [agent], and [pid], [lag], [penalty] as its pid, lag, penalty
  ShieldConfig shield;       // [shield]
  EnvSettings env;           // [env]
  TrainSettings train;       // [train]
  EvalSettings eval;         // [eval]
  ConnectionSettings connection;  // [connection]
};

// Training episode i of a run with seed s uses env seed s * kTrainSeedStride + i (disjoint from eval seeds).
inline constexpr std::uint64_t kTrainSeedStride = 1000000;

// The defaults with agent.algorithm = algorithm ("pasac", "pasac_pidlag", "pasac_lag" or "pasac_penalty"); every
// other key's default is the same for all four.
TrainConfig default_config(const std::string& algorithm);
// The keys that moved to another table, old "section.key" -> new "section.key"; files and overrides may use either.
const std::vector<std::pair<std::string, std::string>>& key_aliases();
// Reads a TOML file over the defaults (old key names included), then applies overrides "section.key=value"
// (TOML syntax for the value). Throws std::invalid_argument naming the file, key and problem
// (unknown key, wrong type, out of range, a key given under both its names).
TrainConfig load_config(const std::string& path, const std::vector<std::string>& overrides);
// Applies overrides to a config (same rules as load_config).
void apply_overrides(TrainConfig& config, const std::vector<std::string>& overrides);
// Checks every value; throws std::invalid_argument naming the first bad key.
void validate(const TrainConfig& config);
// The config as a TOML document, each key with its documentation comment.
std::string to_toml(const TrainConfig& config);
// Whether the training reward includes r_collision, resolving "auto" by algorithm.
bool training_reward_includes_collision(const TrainConfig& config);
// What a policy trained with config drives with besides its actor: both shields, the ego's lane-change mode and
// actuator lag (the learner gets them to keep with its checkpoints and exported policies).
agent::DrivingSettings driving_settings(const TrainConfig& config);

}  // namespace lc::app
