#include "train_config.hpp"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <toml.hpp>

namespace lc::app {
namespace {

using agent::Algorithm;

// One config key: where it lives, what it means, how to read and write it.
struct Field {
  std::string section;  // TOML table
  std::string key;      // key in the table
  std::string doc;      // meaning, unit and default
  std::function<void(TrainConfig&, const toml::value&)> read;  // throws std::exception on a bad value
  std::function<std::string(const TrainConfig&)> write;        // TOML literal
};

std::string fmt_double(double x) {
  // Shortest of 15 or 17 significant digits that reads back as x.
  std::ostringstream s;
  s << std::setprecision(15) << x;
  if (std::strtod(s.str().c_str(), nullptr) != x) {  // strtod: a subnormal x reads back (std::stod throws on it)
    s.str("");
    s << std::setprecision(std::numeric_limits<double>::max_digits10) << x;
  }
  std::string out = s.str();
  if (out.find_first_of(".eEn") == std::string::npos) out += ".0";
  return out;
}

std::string quoted(const std::string& text) {
  std::string out;
  out.reserve(text.size() + 2);
  out.push_back('"');
  out.append(text);
  out.push_back('"');
  return out;
}

double as_number(const toml::value& v) {
  if (v.is_integer()) return static_cast<double>(v.as_integer());
  if (v.is_floating()) return v.as_floating();
  throw std::invalid_argument("expected a number");
}

std::int64_t as_int(const toml::value& v) {
  if (v.is_integer()) return v.as_integer();
  if (v.is_floating() && std::floor(v.as_floating()) == v.as_floating() && std::abs(v.as_floating()) < 9e18)
    return static_cast<std::int64_t>(v.as_floating());
  throw std::invalid_argument("expected an integer");
}

bool as_bool(const toml::value& v) {
  if (!v.is_boolean()) throw std::invalid_argument("expected true or false");
  return v.as_boolean();
}

std::string as_string(const toml::value& v) {
  if (!v.is_string()) throw std::invalid_argument("expected a string");
  return v.as_string().str;
}

// Field builders for the common types; `get` returns a reference to the member.
template <class Get>
Field number(std::string section, std::string key, std::string doc, Get get) {
  return {std::move(section), std::move(key), std::move(doc),
          [get](TrainConfig& c, const toml::value& v) { get(c) = as_number(v); },
          [get](const TrainConfig& c) { return fmt_double(get(const_cast<TrainConfig&>(c))); }};
}
template <class Get>
Field integer(std::string section, std::string key, std::string doc, Get get) {
  return {std::move(section), std::move(key), std::move(doc),
          [get](TrainConfig& c, const toml::value& v) {
            const std::int64_t x = as_int(v);
            using T = std::remove_reference_t<decltype(get(c))>;
            if (std::is_unsigned_v<T> && x < 0) throw std::invalid_argument("expected a non-negative integer");
            get(c) = static_cast<T>(x);
          },
          [get](const TrainConfig& c) { return std::to_string(get(const_cast<TrainConfig&>(c))); }};
}
template <class Get>
Field boolean(std::string section, std::string key, std::string doc, Get get) {
  return {std::move(section), std::move(key), std::move(doc),
          [get](TrainConfig& c, const toml::value& v) { get(c) = as_bool(v); },
          [get](const TrainConfig& c) { return std::string(get(const_cast<TrainConfig&>(c)) ? "true" : "false"); }};
}
template <class Get>
Field int_list(std::string section, std::string key, std::string doc, Get get) {
  return {std::move(section), std::move(key), std::move(doc),
          [get](TrainConfig& c, const toml::value& v) {
            if (!v.is_array()) throw std::invalid_argument("expected an array of integers");
            std::vector<int> out;
            for (const auto& x : v.as_array()) out.push_back(static_cast<int>(as_int(x)));
            get(c) = out;
          },
          [get](const TrainConfig& c) {
            std::string s = "[";
            for (int x : get(const_cast<TrainConfig&>(c))) {
              if (s.size() > 1) s += ", ";
              s += std::to_string(x);
            }
            return s + "]";
          }};
}

// Every key of the config, in file order.
const std::vector<Field>& fields() {
  static const std::vector<Field> all = [] {
    std::vector<Field> f;
    f.push_back({"agent", "algorithm", "the learner: \"pasac_pidlag\" or \"pasac\" (the paper's), or the safe-RL baselines \"pasac_lag\" (lambda by gradient ascent, [lag]) and \"pasac_penalty\" (a fixed lambda, [penalty]); every one but pasac trains a cost critic and the actor on (L_r + lambda L_c) / (1 + lambda). It sets no other key's default; env.reward_collision = auto reads it (r_collision in PASAC's training reward only)",
                 [](TrainConfig& c, const toml::value& v) { c.agent.algorithm = agent::parse_algorithm(as_string(v)); },
                 [](const TrainConfig& c) { return quoted(agent::algorithm_name(c.agent.algorithm)); }});
    f.push_back(number("agent", "gamma", "discount factor per 0.1 s step (0.99)", [](TrainConfig& c) -> double& { return c.agent.gamma; }));
    f.push_back(number("agent", "alpha", "fixed entropy temperature (0.2)", [](TrainConfig& c) -> double& { return c.agent.alpha; }));
    f.push_back(number("agent", "actor_lr", "Adam learning rate of the actor (1e-4)", [](TrainConfig& c) -> double& { return c.agent.actor_lr; }));
    f.push_back(number("agent", "critic_lr", "Adam learning rate of the critics (3e-4)", [](TrainConfig& c) -> double& { return c.agent.critic_lr; }));
    f.push_back(integer("agent", "batch_size", "transitions per gradient step (256)", [](TrainConfig& c) -> int& { return c.agent.batch_size; }));
    f.push_back(integer("agent", "buffer_capacity", "replay buffer size, transitions (1000000)", [](TrainConfig& c) -> std::int64_t& { return c.agent.buffer_capacity; }));
    f.push_back(integer("agent", "learning_starts", "env steps with uniform random actions before learning (10000)", [](TrainConfig& c) -> std::int64_t& { return c.agent.learning_starts; }));
    f.push_back(number("agent", "tau", "Polyak factor of the target critics (0.005)", [](TrainConfig& c) -> double& { return c.agent.tau; }));
    f.push_back(int_list("agent", "actor_hidden", "actor hidden layer widths, ReLU ([256, 256])", [](TrainConfig& c) -> std::vector<int>& { return c.agent.actor_hidden; }));
    f.push_back(int_list("agent", "critic_hidden", "critic hidden layer widths, ReLU ([256, 256])", [](TrainConfig& c) -> std::vector<int>& { return c.agent.critic_hidden; }));
    f.push_back(number("agent", "log_std_min", "lower clamp of the log-std head (-20)", [](TrainConfig& c) -> double& { return c.agent.log_std_min; }));
    f.push_back(number("agent", "log_std_max", "upper clamp of the log-std head (2)", [](TrainConfig& c) -> double& { return c.agent.log_std_max; }));
    f.push_back(boolean("agent", "normalize_observations", "scale states from the env spec's bounds to [-1, 1] (true)", [](TrainConfig& c) -> bool& { return c.agent.normalize_observations; }));
    f.push_back(boolean("agent", "critic_action_scaled", "critics see (a_c - b) / k in [-1, 1] instead of m/s^2 (true)", [](TrainConfig& c) -> bool& { return c.agent.critic_action_scaled; }));
    f.push_back(boolean("agent", "actor_sees_accel", "the actor sees a_ego, as in the paper; false holds that input at 0 so the policy cannot respond to its own last acceleration (the critics still see it) (true)", [](TrainConfig& c) -> bool& { return c.agent.actor_sees_accel; }));
    f.push_back({"agent", "phase_input", "decision-phase input of the actor and every critic: \"none\" (the state only, the paper), \"mask\" (one more input, 1 on a decision step, every 10th step, else 0) or \"countdown\" (one more input, steps to the next decision step / 10, in [0, 0.9]); kept with the exported policy",
                 [](TrainConfig& c, const toml::value& v) { c.agent.phase_input = agent::parse_phase_input(as_string(v)); },
                 [](const TrainConfig& c) { return quoted(agent::phase_input_name(c.agent.phase_input)); }});
    f.push_back({"agent", "lane_change_head_loss", "what the actor's lane-change logits minimise: \"reverse_kl\" (the SAC objective sum_d p_d (alpha log p_d - Q_d), the paper; its gradient vanishes where the head saturates) or \"forward_kl\" (the cross-entropy against softmax(Q / alpha), gradient alpha (p - softmax(Q / alpha)), the same minimum); training only",
                 [](TrainConfig& c, const toml::value& v) { c.agent.lane_change_head_loss = agent::parse_lane_change_head_loss(as_string(v)); },
                 [](const TrainConfig& c) { return quoted(agent::lane_change_head_loss_name(c.agent.lane_change_head_loss)); }});
    f.push_back(number("agent", "action_smoothness_weight", "w of the actor's temporal smoothness term w mean (a(s) - a(s'))^2 over the replay batch's non-terminal transitions, a = b + k tanh(mu) the deterministic acceleration command, so that the policy does not jump when its inputs do (a vehicle entering or leaving the 200 m range); per (m/s^2)^2, a finite number >= 0; training only; not the paper (0)", [](TrainConfig& c) -> double& { return c.agent.action_smoothness_weight; }));
    f.push_back(boolean("agent", "logprob_includes_scale", "log pi_c includes -log k, the density of a_c in m/s^2 (true)", [](TrainConfig& c) -> bool& { return c.agent.logprob_includes_scale; }));
    f.push_back(integer("agent", "jc_window_episodes", "Jc = mean cost of this many last finished episodes (10)", [](TrainConfig& c) -> int& { return c.agent.jc_window_episodes; }));
    f.push_back(number("pid", "kp", "proportional gain (2e-6)", [](TrainConfig& c) -> double& { return c.agent.pid.kp; }));
    f.push_back(number("pid", "ki", "integral gain (2e-7)", [](TrainConfig& c) -> double& { return c.agent.pid.ki; }));
    f.push_back(number("pid", "kd", "derivative gain (1e-7)", [](TrainConfig& c) -> double& { return c.agent.pid.kd; }));
    f.push_back(number("pid", "cost_limit", "d: allowed mean episode cost, undiscounted, cost units; the d of every Lagrangian method (pasac_pidlag and pasac_lag) (0)", [](TrainConfig& c) -> double& { return c.agent.pid.cost_limit; }));
    f.push_back(number("pid", "lambda_init", "lambda before the first update, of every Lagrangian method (pasac_pidlag and pasac_lag) (0.001)", [](TrainConfig& c) -> double& { return c.agent.pid.lambda_init; }));
    f.push_back(number("pid", "lambda_max", "upper bound of lambda, of every Lagrangian method (pasac_pidlag after the PID's max(0, .), its integral left unclamped; pasac_lag after each Adam step), a number >= lambda_init; inf leaves lambda unbounded, the paper (inf)", [](TrainConfig& c) -> double& { return c.agent.pid.lambda_max; }));
    f.push_back({"pid", "pid_form", "\"positional\" (Stooke et al., OmniSafe) or \"incremental\" (the paper's pseudocode)",
                 [](TrainConfig& c, const toml::value& v) { c.agent.pid.form = agent::parse_pid_form(as_string(v)); },
                 [](const TrainConfig& c) { return quoted(agent::pid_form_name(c.agent.pid.form)); }});
    f.push_back(number("pid", "delta_p_ema_alpha", "a_p in [0, 1): the P term uses p = a_p p + (1 - a_p) e, a moving average of the error starting at 0; 0 uses e itself, the paper's reading (0)", [](TrainConfig& c) -> double& { return c.agent.pid.delta_p_ema_alpha; }));
    f.push_back(number("pid", "delta_d_ema_alpha", "a_d in [0, 1): the D term uses c = a_d c + (1 - a_d) Jc, a moving average of Jc starting at 0; 0 uses Jc itself, the paper's reading (0)", [](TrainConfig& c) -> double& { return c.agent.pid.delta_d_ema_alpha; }));
    f.push_back({"pid", "d_delay_updates", "an integer in [1, 100000]: the D term is max(0, c - c of this many updates earlier), the oldest kept while fewer have run; 1 compares with the previous update, the paper's reading (1)",
                 [](TrainConfig& c, const toml::value& v) {
                   const std::int64_t x = as_int(v);
                   if (x < 1 || x > agent::kMaxDDelayUpdates)
                     throw std::invalid_argument("expected an integer in [1, " + std::to_string(agent::kMaxDDelayUpdates) + "], got " + std::to_string(x));
                   c.agent.pid.d_delay_updates = static_cast<int>(x);
                 },
                 [](const TrainConfig& c) { return std::to_string(c.agent.pid.d_delay_updates); }});
    f.push_back(number("lag", "lambda_lr", "pasac_lag: Adam step size of lambda on the loss -lambda (Jc - pid.cost_limit), one step after every gradient step once an episode has finished, then lambda clamped to [0, pid.lambda_max]; lambda per update, a finite number > 0. Adam divides by the gradient's RMS, so lambda moves by about this much per update whatever the cost's scale: 1e-4 is about 0.1 per 1,000 updates, slow beside the Jc window (10 episodes of up to 2,000 steps) yet up to 40 over 400,000 updates (1e-4)", [](TrainConfig& c) -> double& { return c.agent.lag.lambda_lr; }));
    f.push_back(number("penalty", "lambda", "pasac_penalty: the fixed lambda of the actor loss (L_r + lambda L_c) / (1 + lambda), never updated, a finite number >= 0 (1)", [](TrainConfig& c) -> double& { return c.agent.penalty.lambda; }));
    f.push_back(boolean("shield", "lane_change", "mask lane changes into unsafe gaps when acting, so in the stored transitions and every target, and keep the mask with the exported policy; not the paper (false)", [](TrainConfig& c) -> bool& { return c.shield.lane_change.enabled; }));
    f.push_back(number("shield", "lane_change_min_gap_m", "lane-change shield: least front and rear bumper gap on the target lane, m (10)", [](TrainConfig& c) -> double& { return c.shield.lane_change.min_gap_m; }));
    f.push_back(number("shield", "lane_change_min_ttc_s", "lane-change shield: least TTC to the target lane's front and rear vehicles, s (2.7)", [](TrainConfig& c) -> double& { return c.shield.lane_change.min_ttc_s; }));
    f.push_back(boolean("shield", "longitudinal", "cap the acceleration so that the ego's speed stays under v_F0 + sqrt(2 brake (d_F0 - gap)), the speed from which braking at longitudinal_brake_mps2 matches the leader's speed longitudinal_gap_m behind it (after env.accel_lag_alpha's lag); in training and evaluation, kept with the exported policy; not the paper (false)", [](TrainConfig& c) -> bool& { return c.shield.longitudinal.enabled; }));
    f.push_back(number("shield", "longitudinal_gap_m", "longitudinal shield: bumper gap to the leader once its speed is matched, m >= 0 (2)", [](TrainConfig& c) -> double& { return c.shield.longitudinal.min_gap_m; }));
    f.push_back(number("shield", "longitudinal_brake_mps2", "longitudinal shield: the constant braking its speed bound plans with, m/s^2 > 0 (0.5)", [](TrainConfig& c) -> double& { return c.shield.longitudinal.brake_mps2; }));
    f.push_back({"shield", "longitudinal_replay", "longitudinal shield, training: the acceleration the replay stores for a step the shield capped: \"executed\" (the capped command) or \"proposed\" (the policy's own, as if the shield were part of the environment, so the critics learn what proposing it leads to) (\"executed\")",
                 [](TrainConfig& c, const toml::value& v) { c.shield.longitudinal_replay = parse_shield_replay(as_string(v)); },
                 [](const TrainConfig& c) { return quoted(shield_replay_name(c.shield.longitudinal_replay)); }});
    f.push_back(number("shield", "longitudinal_penalty", "longitudinal shield, training: the training reward loses this x (proposed - capped command) on a step the shield capped, per m/s^2, a finite number >= 0; needs longitudinal_replay = \"proposed\" (0)", [](TrainConfig& c) -> double& { return c.shield.longitudinal_penalty; }));
    f.push_back(number("env", "density_veh_per_km", "training traffic density, veh/km (15)", [](TrainConfig& c) -> double& { return c.env.density_veh_per_km; }));
    f.push_back(number("env", "density_spread_veh_per_km", "each training episode's density drawn uniformly from [density_veh_per_km - spread, density_veh_per_km + spread) with the episode's seed (the same on a resume), veh/km, a finite number >= 0 below density_veh_per_km; evaluation keeps eval.densities; 0 trains every episode at density_veh_per_km, the paper (0)", [](TrainConfig& c) -> double& { return c.env.density_spread_veh_per_km; }));
    f.push_back(boolean("env", "density_per_lane", "density counts vehicles per lane; false: both lanes together (true)", [](TrainConfig& c) -> bool& { return c.env.density_per_lane; }));
    f.push_back(number("env", "time_limit_s", "episode truncated after this much sim time, s (200)", [](TrainConfig& c) -> double& { return c.env.time_limit_s; }));
    f.push_back({"env", "ego_lane_change_mode", "SUMO lane-change mode of the agent's ego, an integer in [0, 4095], sent with every reset and kept with the exported policy, which is evaluated with it: 0 executes every commanded change whatever the gaps, 512 refuses (and retries for the request's 1 s) one that would violate the other drivers' speed and brake gaps; the paper says nothing (0)",
                 [](TrainConfig& c, const toml::value& v) {
                   const std::int64_t x = as_int(v);
                   if (x < 0 || x > agent::kMaxEgoLaneChangeMode)
                     throw std::invalid_argument("expected an integer in [0, 4095], got " + std::to_string(x));
                   c.env.ego_lane_change_mode = static_cast<int>(x);
                 },
                 [](const TrainConfig& c) { return std::to_string(c.env.ego_lane_change_mode); }});
    f.push_back(number("env", "accel_lag_alpha", "actuator lag of the agent's ego, a number in (0, 1], sent with every reset and kept with the exported policy, which is evaluated with it: the executed acceleration is a_{t-1} + alpha (a_cmd - a_{t-1}), a_{t-1} the previous step's executed one (0 after a reset); 1 executes the command itself, the paper (1)", [](TrainConfig& c) -> double& { return c.env.accel_lag_alpha; }));
    f.push_back(number("env", "jerk_weight", "r_jerk = -jerk_weight |a_t - a_{t-1}|, per m/s^2, a finite number >= 0, of the training reward (evaluation reports eval.jerk_weight's) (0.005)", [](TrainConfig& c) -> double& { return c.env.jerk_weight; }));
    f.push_back(number("env", "collision_cost", "cost added on the step the ego collides, in the training transitions and in the episode cost the PID Lagrangian sees, a finite number >= 0; 0 leaves the TTC cost alone, the paper, where a contact step costs 0 (0)", [](TrainConfig& c) -> double& { return c.env.collision_cost; }));
    f.push_back(boolean("env", "collision_violates_limit", "the step the ego collides on costs at least pid.cost_limit (d, the allowed mean episode cost): max(TTC cost + collision_cost, d), so that no crash is cheaper for the cost critic than an episode driven within the limit; in the training cost and in evaluation's constraint_cost; not the paper (false)", [](TrainConfig& c) -> bool& { return c.env.collision_violates_limit; }));
    f.push_back(boolean("env", "cut_in_cost", "a step on which a lane change is executed costs at least 1 when, in the state the change was decided from, the target lane's leader or follower has 0 < TTC < the env's TTC threshold (2.7 s) or a gap <= 0, so a change that leads to a crash is costed the step it is made; in the training cost and in evaluation's constraint_cost; not the paper (false)", [](TrainConfig& c) -> bool& { return c.env.cut_in_cost; }));
    f.push_back({"env", "reward_collision", "r_collision in the training reward: \"auto\" (PASAC yes, PASAC-PIDLag, -Lag and -Penalty no), \"include\", \"exclude\" (\"auto\")",
                 [](TrainConfig& c, const toml::value& v) { c.env.reward_collision = parse_reward_collision(as_string(v)); },
                 [](const TrainConfig& c) { return quoted(reward_collision_name(c.env.reward_collision)); }});
    f.push_back(integer("train", "total_steps", "environment steps to train for (400000)", [](TrainConfig& c) -> std::int64_t& { return c.train.total_steps; }));
    f.push_back(integer("train", "seed", "run seed: networks, noise, replay sampling and episode seeds (1)", [](TrainConfig& c) -> std::uint64_t& { return c.train.seed; }));
    f.push_back(number("train", "updates_per_step", "gradient steps per environment step after learning_starts (1)", [](TrainConfig& c) -> double& { return c.train.updates_per_step; }));
    f.push_back(integer("train", "log_every_steps", "a progress.csv row and progress line every this many env steps (1000)", [](TrainConfig& c) -> std::int64_t& { return c.train.log_every_steps; }));
    f.push_back(integer("train", "checkpoint_every_steps", "a checkpoint every this many env steps; 0: only at the end (50000)", [](TrainConfig& c) -> std::int64_t& { return c.train.checkpoint_every_steps; }));
    f.push_back(boolean("train", "checkpoint_buffer", "checkpoints include the replay buffer, so a resume is exact; <= 96 MB at 1e6 transitions (true)", [](TrainConfig& c) -> bool& { return c.train.checkpoint_buffer; }));
    f.push_back(boolean("train", "overlap", "step the environments while the gradient step runs, on two threads (true)", [](TrainConfig& c) -> bool& { return c.train.overlap; }));
    f.push_back(integer("eval", "episodes", "evaluation episodes per density and controller (400)", [](TrainConfig& c) -> std::int64_t& { return c.eval.episodes; }));
    f.push_back({"eval", "densities", "densities to evaluate, veh/km ([10, 15, 18])",
                 [](TrainConfig& c, const toml::value& v) {
                   if (!v.is_array()) throw std::invalid_argument("expected an array of numbers");
                   c.eval.densities.clear();
                   for (const auto& x : v.as_array()) c.eval.densities.push_back(as_number(x));
                 },
                 [](const TrainConfig& c) {
                   std::string s = "[";
                   for (double d : c.eval.densities) {
                     if (s.size() > 1) s += ", ";
                     s += fmt_double(d);
                   }
                   return s + "]";
                 }});
    f.push_back(integer("eval", "seed_base", "evaluation episode j uses env seed seed_base + j (1000000000000)", [](TrainConfig& c) -> std::uint64_t& { return c.eval.seed_base; }));
    f.push_back(number("eval", "jerk_weight", "r_jerk weight of the reported reward, the same for every controller, per m/s^2, a finite number >= 0 (0.005, the paper's reward, whatever env.jerk_weight trained with)", [](TrainConfig& c) -> double& { return c.eval.jerk_weight; }));
    f.push_back(boolean("eval", "lane_change_shield", "also shield policies trained without it: lane changes only when the target lane's gaps are >= 10 m and its TTCs >= 2.7 s; a study, not the paper (false)", [](TrainConfig& c) -> bool& { return c.eval.lane_change_shield; }));
    f.push_back({"eval", "longitudinal_shield", "the longitudinal shield each policy is evaluated with: \"policy\" (the one it was trained with, none if it had none), \"on\" (also give policies trained without it one, with shield.longitudinal_gap_m and shield.longitudinal_brake_mps2; a study, not the paper) or \"off\" (none, even for a policy trained with one: the learned actor alone); older configs' false reads as \"policy\", true as \"on\" (\"policy\")",
                 [](TrainConfig& c, const toml::value& v) {
                   c.eval.longitudinal_shield = v.is_boolean() ? (v.as_boolean() ? EvalLongitudinalShield::kOn : EvalLongitudinalShield::kPolicy)
                                                               : parse_eval_longitudinal_shield(as_string(v));
                 },
                 [](const TrainConfig& c) { return quoted(eval_longitudinal_shield_name(c.eval.longitudinal_shield)); }});
    f.push_back(integer("eval", "trace_episodes", "per-step traces written for the first this many episodes (20)", [](TrainConfig& c) -> std::int64_t& { return c.eval.trace_episodes; }));
    f.push_back(boolean("eval", "trace_collisions", "also write the per-step trace of every episode that ends in a collision, whatever its number (true)", [](TrainConfig& c) -> bool& { return c.eval.trace_collisions; }));
    f.push_back(number("connection", "reply_timeout_s", "a bridge that does not answer a request within this long is taken as failed: a bound on step_timeout_s and reset_timeout_s (older configs' only timeout, read as before), s (120)", [](TrainConfig& c) -> double& { return c.connection.reply_timeout_s; }));
    f.push_back(number("connection", "step_timeout_s", "a bridge that does not answer a step (or hello, spec, close) within this long is taken as failed; a step takes milliseconds, and the launch scripts' supervisors restart a hung SUMO or bridge within about 6 s, s (10)", [](TrainConfig& c) -> double& { return c.connection.step_timeout_s; }));
    f.push_back(number("connection", "reset_timeout_s", "the same for a reset, which may wait for a restarted SUMO (the bridge's --sumo-reconnect-timeout-s, 60 s) and load it, s (120)", [](TrainConfig& c) -> double& { return c.connection.reset_timeout_s; }));
    f.push_back(number("connection", "unreachable_limit_s", "a bridge that cannot serve for this long ends the run, with a checkpoint, s (300)", [](TrainConfig& c) -> double& { return c.connection.unreachable_limit_s; }));
    f.push_back(number("connection", "retry_initial_s", "first wait before reconnecting to a failed bridge, doubling after each failed attempt, s (0.5)", [](TrainConfig& c) -> double& { return c.connection.retry_initial_s; }));
    f.push_back(number("connection", "retry_max_s", "longest wait between reconnection attempts, s (10)", [](TrainConfig& c) -> double& { return c.connection.retry_max_s; }));
    return f;
  }();
  return all;
}

// Keys that moved to another table: old "section.key" -> new "section.key" (the new one a key of fields()).
const std::vector<std::pair<std::string, std::string>>& aliases() {
  static const std::vector<std::pair<std::string, std::string>> all = {
      {"agent.lane_change_shield", "shield.lane_change"},
      {"agent.shield_min_gap_m", "shield.lane_change_min_gap_m"},
      {"agent.shield_min_ttc_s", "shield.lane_change_min_ttc_s"},
      {"agent.longitudinal_shield", "shield.longitudinal"},
      {"agent.longitudinal_shield_gap_m", "shield.longitudinal_gap_m"},
      {"agent.longitudinal_shield_brake_mps2", "shield.longitudinal_brake_mps2"},
      {"agent.longitudinal_shield_replay", "shield.longitudinal_replay"},
      {"agent.longitudinal_shield_penalty", "shield.longitudinal_penalty"},
  };
  return all;
}

// The field of section.key under its name today, or null.
const Field* find_field(const std::string& section, const std::string& key) {
  for (const auto& f : fields())
    if (f.section == section && f.key == key) return &f;
  return nullptr;
}

// A key as a file or an override names it: the field it sets, and how to name it in errors ("section.key", or
// "old.key (now new.key)" for an old name).
struct NamedField {
  const Field* field = nullptr;  // null: an unknown key
  std::string name;              // the key as written, with its new name if it is an old one
};

// The field section.key sets, under its name today or an old one.
NamedField lookup(const std::string& section, const std::string& key) {
  if (const Field* f = find_field(section, key)) return {f, section + "." + key};
  const std::string written = section + "." + key;
  for (const auto& [old_key, new_key] : aliases()) {
    if (old_key != written) continue;
    const auto dot = new_key.find('.');
    return {find_field(new_key.substr(0, dot), new_key.substr(dot + 1)), written + " (now " + new_key + ")"};
  }
  return {nullptr, written};
}

// The error for a key no table has, saying where every key is listed.
std::string unknown_key(const std::string& name) {
  return "unknown key " + name + " (every key, its type and default: `agent print-config`, configs/README.md)";
}

void read_field(TrainConfig& c, const NamedField& f, const toml::value& v, const std::string& where) {
  try {
    f.field->read(c, v);
  } catch (const std::exception& e) {
    throw std::invalid_argument(where + ": " + f.name + ": " + e.what() + " (" + f.field->doc + ")");
  }
}

// Reads every key of a parsed document into c; unknown tables or keys, and a key given under both its names, are
// errors.
void read_document(TrainConfig& c, const toml::value& doc, const std::string& where) {
  if (!doc.is_table()) throw std::invalid_argument(where + ": not a TOML table");
  std::map<const Field*, std::string> seen;  // each field read, with the name it was read under
  for (const auto& [section, table] : doc.as_table()) {
    if (!table.is_table()) throw std::invalid_argument(where + ": top-level key '" + section + "' is not a [section]");
    for (const auto& [key, value] : table.as_table()) {
      const NamedField f = lookup(section, key);
      if (!f.field) throw std::invalid_argument(where + ": " + unknown_key(f.name));
      const auto [it, first] = seen.emplace(f.field, f.name);
      if (!first)
        throw std::invalid_argument(where + ": " + f.field->section + "." + f.field->key + " is given twice, as " +
                                    it->second + " and as " + f.name + " (keep one)");
      read_field(c, f, value, where);
    }
  }
}

}  // namespace

EvalLongitudinalShield parse_eval_longitudinal_shield(const std::string& text) {
  if (text == "policy") return EvalLongitudinalShield::kPolicy;
  if (text == "on") return EvalLongitudinalShield::kOn;
  if (text == "off") return EvalLongitudinalShield::kOff;
  throw std::invalid_argument("expected \"policy\", \"on\" or \"off\" (or, as older configs, false or true), got \"" + text + "\"");
}

std::string eval_longitudinal_shield_name(EvalLongitudinalShield mode) {
  switch (mode) {
    case EvalLongitudinalShield::kPolicy:
      return "policy";
    case EvalLongitudinalShield::kOn:
      return "on";
    case EvalLongitudinalShield::kOff:
      return "off";
  }
  return "policy";
}

RewardCollision parse_reward_collision(const std::string& name) {
  if (name == "auto") return RewardCollision::kAuto;
  if (name == "include") return RewardCollision::kInclude;
  if (name == "exclude") return RewardCollision::kExclude;
  throw std::invalid_argument("unknown reward_collision '" + name + "' (expected auto, include or exclude)");
}

std::string reward_collision_name(RewardCollision mode) {
  switch (mode) {
    case RewardCollision::kAuto: return "auto";
    case RewardCollision::kInclude: return "include";
    case RewardCollision::kExclude: return "exclude";
  }
  return "unknown";
}

ShieldReplay parse_shield_replay(const std::string& name) {
  if (name == "executed") return ShieldReplay::kExecuted;
  if (name == "proposed") return ShieldReplay::kProposed;
  throw std::invalid_argument("unknown longitudinal_replay '" + name + "' (expected executed or proposed)");
}

std::string shield_replay_name(ShieldReplay replay) {
  switch (replay) {
    case ShieldReplay::kExecuted: return "executed";
    case ShieldReplay::kProposed: return "proposed";
  }
  return "unknown";
}

TrainConfig default_config(const std::string& algorithm) {
  TrainConfig c;
  c.agent.algorithm = agent::parse_algorithm(algorithm);
  return c;
}

const std::vector<std::pair<std::string, std::string>>& key_aliases() { return aliases(); }

void apply_overrides(TrainConfig& config, const std::vector<std::string>& overrides) {
  for (const auto& item : overrides) {
    const auto eq = item.find('=');
    const auto dot = item.find('.');
    if (eq == std::string::npos || dot == std::string::npos || dot > eq)
      throw std::invalid_argument("override '" + item + "': expected section.key=value");
    const std::string section = item.substr(0, dot);
    const std::string key = item.substr(dot + 1, eq - dot - 1);
    const NamedField f = lookup(section, key);
    if (!f.field) throw std::invalid_argument("override '" + item + "': " + unknown_key(f.name));
    std::string literal = item.substr(eq + 1);
    // Bare words (pasac, positional) are taken as strings.
    std::istringstream text("v = " + literal);
    toml::value doc;
    try {
      doc = toml::parse(text, "override");
    } catch (const std::exception&) {
      std::istringstream quoted("v = \"" + literal + "\"");
      doc = toml::parse(quoted, "override");
    }
    read_field(config, f, doc.as_table().at("v"), "override '" + item + "'");
  }
}

TrainConfig load_config(const std::string& path, const std::vector<std::string>& overrides) {
  TrainConfig c;
  if (!path.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
      throw std::invalid_argument("config file " + path + " not found (give an existing TOML file, e.g. configs/pasac_pidlag.toml)");
    toml::value doc;
    try {
      doc = toml::parse(path);
    } catch (const std::exception& e) {
      throw std::invalid_argument("config " + path + ": " + e.what());
    }
    read_document(c, doc, "config " + path);  // over the defaults, which no key (agent.algorithm included) changes
  }
  apply_overrides(c, overrides);
  validate(c);
  return c;
}

void validate(const TrainConfig& c) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("invalid config: " + what + " (fix the file or the --set override)");
  };
  require(c.env.ego_lane_change_mode >= 0 && c.env.ego_lane_change_mode <= agent::kMaxEgoLaneChangeMode,
          "env.ego_lane_change_mode must be an integer in [0, 4095] (a SUMO lane-change mode), got " +
              std::to_string(c.env.ego_lane_change_mode));
  require(std::isfinite(c.env.accel_lag_alpha) && c.env.accel_lag_alpha > 0 && c.env.accel_lag_alpha <= 1,
          "env.accel_lag_alpha must be a number in (0, 1] (1: no lag), got " + fmt_double(c.env.accel_lag_alpha));
  c.agent.validate();
  const ShieldConfig& s = c.shield;
  require(std::isfinite(s.lane_change.min_gap_m) && s.lane_change.min_gap_m >= 0,
          "shield.lane_change_min_gap_m must be a finite number >= 0, got " + fmt_double(s.lane_change.min_gap_m));
  require(std::isfinite(s.lane_change.min_ttc_s) && s.lane_change.min_ttc_s >= 0,
          "shield.lane_change_min_ttc_s must be a finite number >= 0, got " + fmt_double(s.lane_change.min_ttc_s));
  require(std::isfinite(s.longitudinal.min_gap_m) && s.longitudinal.min_gap_m >= 0,
          "shield.longitudinal_gap_m must be a finite number >= 0, got " + fmt_double(s.longitudinal.min_gap_m));
  require(std::isfinite(s.longitudinal.brake_mps2) && s.longitudinal.brake_mps2 > 0,
          "shield.longitudinal_brake_mps2 must be a finite number > 0, got " + fmt_double(s.longitudinal.brake_mps2));
  require(std::isfinite(s.longitudinal_penalty) && s.longitudinal_penalty >= 0,
          "shield.longitudinal_penalty must be a finite number >= 0, got " + fmt_double(s.longitudinal_penalty));
  require(s.longitudinal_penalty == 0 || s.longitudinal_replay == ShieldReplay::kProposed,
          "shield.longitudinal_penalty > 0 needs shield.longitudinal_replay = \"proposed\" (the penalty is a function "
          "of the proposed acceleration, which the replay must then store)");
  driving_settings(c).validate();
  require(std::isfinite(c.env.density_veh_per_km) && c.env.density_veh_per_km > 0 && c.env.density_veh_per_km <= 150,
          "env.density_veh_per_km must be in (0, 150]");
  require(std::isfinite(c.env.density_spread_veh_per_km) && c.env.density_spread_veh_per_km >= 0 &&
              c.env.density_spread_veh_per_km < c.env.density_veh_per_km &&
              c.env.density_veh_per_km + c.env.density_spread_veh_per_km <= 150,
          "env.density_spread_veh_per_km must be a finite number >= 0 that keeps every training density in (0, 150] "
          "(below env.density_veh_per_km " + fmt_double(c.env.density_veh_per_km) + "), got " +
              fmt_double(c.env.density_spread_veh_per_km));
  require(std::isfinite(c.env.time_limit_s) && c.env.time_limit_s > 0, "env.time_limit_s must be > 0");
  require(std::isfinite(c.env.collision_cost) && c.env.collision_cost >= 0,
          "env.collision_cost must be a finite number >= 0, got " + fmt_double(c.env.collision_cost));
  require(std::isfinite(c.eval.jerk_weight) && c.eval.jerk_weight >= 0,
          "eval.jerk_weight must be a finite number >= 0, got " + fmt_double(c.eval.jerk_weight));
  require(std::isfinite(c.env.jerk_weight) && c.env.jerk_weight >= 0,
          "env.jerk_weight must be a finite number >= 0, got " + fmt_double(c.env.jerk_weight));
  require(c.train.total_steps > 0, "train.total_steps must be > 0");
  require(std::isfinite(c.train.updates_per_step) && c.train.updates_per_step >= 0 && c.train.updates_per_step <= 16,
          "train.updates_per_step must be in [0, 16]");
  require(c.train.log_every_steps > 0, "train.log_every_steps must be > 0");
  require(c.train.checkpoint_every_steps >= 0, "train.checkpoint_every_steps must be >= 0");
  require(c.train.seed < 1000000, "train.seed must be < 1000000 (episode seeds are seed * 1e6 + episode)");
  require(c.eval.episodes > 0, "eval.episodes must be > 0");
  require(!c.eval.densities.empty(), "eval.densities must not be empty");
  for (double d : c.eval.densities) require(std::isfinite(d) && d > 0 && d <= 150, "eval.densities must be in (0, 150]");
  require(c.eval.seed_base >= kTrainSeedStride * 1000000, "eval.seed_base must be >= 1e12 (disjoint from training seeds)");
  require(c.eval.trace_episodes >= 0, "eval.trace_episodes must be >= 0");
  const auto& n = c.connection;
  require(std::isfinite(n.reply_timeout_s) && n.reply_timeout_s > 0, "connection.reply_timeout_s must be > 0");
  require(std::isfinite(n.step_timeout_s) && n.step_timeout_s > 0, "connection.step_timeout_s must be > 0");
  require(std::isfinite(n.reset_timeout_s) && n.reset_timeout_s > 0, "connection.reset_timeout_s must be > 0");
  require(std::isfinite(n.unreachable_limit_s) && n.unreachable_limit_s > 0, "connection.unreachable_limit_s must be > 0");
  require(std::isfinite(n.retry_initial_s) && n.retry_initial_s > 0 && n.retry_initial_s <= n.retry_max_s,
          "connection.retry_initial_s must be > 0 and <= connection.retry_max_s");
  require(std::isfinite(n.retry_max_s) && n.retry_max_s <= 3600, "connection.retry_max_s must be <= 3600");
}

std::string to_toml(const TrainConfig& c) {
  std::ostringstream out;
  out << "# Safe lane change: agent configuration. Every key, its meaning, unit and (paper) default.\n";
  std::string section;
  for (const auto& f : fields()) {
    if (f.section != section) {
      section = f.section;
      out << "\n[" << section << "]\n";
    }
    out << "# " << f.doc << "\n" << f.key << " = " << f.write(c) << "\n";
  }
  return out.str();
}

bool training_reward_includes_collision(const TrainConfig& c) {
  switch (c.env.reward_collision) {
    case RewardCollision::kInclude: return true;
    case RewardCollision::kExclude: return false;
    case RewardCollision::kAuto: break;
  }
  return c.agent.algorithm == Algorithm::kPasac;
}

agent::DrivingSettings driving_settings(const TrainConfig& c) {
  return {c.shield.lane_change, c.env.ego_lane_change_mode, c.shield.longitudinal, c.env.accel_lag_alpha};
}

}  // namespace lc::app
