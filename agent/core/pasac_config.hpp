// Configuration of the PASAC / PASAC-PIDLag learner (docs/design_choices.md, Agent; defaults are the paper's Table 1).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace lc::agent {

// Which algorithm the learner runs.
enum class Algorithm : std::uint32_t {
  kPasac = 0,         // reward critics only
  kPasacPidLag = 1,   // plus a cost critic and a PID Lagrange multiplier
  kPasacLag = 2,      // plus a cost critic and a Lagrange multiplier moved by Adam (gradient ascent)
  kPasacPenalty = 3,  // plus a cost critic and a fixed multiplier (penalty.lambda)
};

// How the PID Lagrangian turns the constraint error into lambda.
enum class PidForm : std::uint32_t {
  kPositional = 0,   // I = max(0, I + Ki e); lambda = max(0, Kp e + I + Kd max(0, de))  (Stooke et al., OmniSafe)
  kIncremental = 1,  // I += e; lambda = max(0, lambda + Kp e + Ki I + Kd de)            (paper's pseudocode)
};

// Which decision-phase input the actor and the critics get besides the state (agent.phase_input).
enum class PhaseInput : std::uint32_t {
  kNone = 0,       // the state only (the paper)
  kMask = 1,       // one more input: 1 on a decision step, else 0
  kCountdown = 2,  // one more input: steps to the next decision step / kDecisionPeriodSteps, in [0, 0.9]
};

// What the actor's lane-change logits minimise (agent.lane_change_head_loss). Both have the soft-greedy target
// q = softmax((min_j Q_j - lambda Qc) / alpha) as their minimum; they differ in the gradient away from it.
enum class LaneChangeHeadLoss : std::uint32_t {
  kReverseKl = 0,  // sum_d p_d (alpha log p_d - Q_d): the SAC objective (the paper); logit gradient p_k (h_k - E_p h)
  kForwardKl = 1,  // alpha sum_d -q_d log p_d with q held fixed: logit gradient alpha (p_k - q_k), which does not
                   // vanish when p saturates on the side the critics disagree with
};

// Env steps from one lane-change decision step to the next (lc::kDecisionPeriodSteps of the protocol).
inline constexpr int kDecisionPeriodSteps = 10;

// Parses "pasac" / "pasac_pidlag" / "pasac_lag" / "pasac_penalty" (also with "-" for "_"); throws
// std::invalid_argument naming the value.
Algorithm parse_algorithm(const std::string& name);
// "pasac", "pasac_pidlag", "pasac_lag" or "pasac_penalty".
std::string algorithm_name(Algorithm algorithm);
// Parses "positional" / "incremental"; throws std::invalid_argument naming the value.
PidForm parse_pid_form(const std::string& name);
// "positional" or "incremental".
std::string pid_form_name(PidForm form);
// Parses "none" / "mask" / "countdown"; throws std::invalid_argument naming the value.
PhaseInput parse_phase_input(const std::string& name);
// "none", "mask" or "countdown".
std::string phase_input_name(PhaseInput phase);
// Network inputs the phase adds: 0 for none, else 1.
int phase_input_width(PhaseInput phase);
// The phase input of a state steps_to_decision env steps before the next decision step (0 on a decision step):
// mask 1 or 0, countdown steps_to_decision / kDecisionPeriodSteps (none: 0). Throws std::invalid_argument
// when steps_to_decision is outside [0, kDecisionPeriodSteps - 1].
double phase_feature(PhaseInput phase, int steps_to_decision);

// Parses "reverse_kl" / "forward_kl"; throws std::invalid_argument naming the value.
LaneChangeHeadLoss parse_lane_change_head_loss(const std::string& name);
// "reverse_kl" or "forward_kl".
std::string lane_change_head_loss_name(LaneChangeHeadLoss loss);

// pid.lambda_max of an unbounded multiplier.
inline constexpr double kUnboundedLambda = std::numeric_limits<double>::infinity();

// Gains and limits of the PID Lagrangian; cost_limit, lambda_init and lambda_max serve every Lagrangian method.
struct PidConfig {
  double kp = 2e-6;            // proportional gain, lambda per unit cost
  double ki = 2e-7;            // integral gain, lambda per unit cost per update
  double kd = 1e-7;            // derivative gain, lambda per unit cost change
  double cost_limit = 0.0;     // d: allowed mean episode cost (undiscounted), cost units
  double lambda_init = 0.001;  // lambda before the first update (positional: also the initial I)
  double lambda_max = kUnboundedLambda;  // upper bound of lambda (PIDLag after max(0, .), Lag after its Adam
                                         // step), >= lambda_init; +infinity: unbounded (the paper)
  PidForm form = PidForm::kPositional;  // pid_form
  double delta_p_ema_alpha = 0.0;  // a_p in [0, 1): P uses p = a_p p + (1 - a_p) e (0: e itself)
  double delta_d_ema_alpha = 0.0;  // a_d in [0, 1): D uses c = a_d c + (1 - a_d) Jc (0: Jc itself)
  int d_delay_updates = 1;         // D = max(0, c - c of this many updates ago), updates, in [1, kMaxDDelayUpdates]
};

// The gradient-ascent multiplier of PASAC-Lag (lagrange_multiplier.hpp); it shares d, lambda_init and lambda_max
// with the PID (PidConfig) and Adam's betas and eps with the networks.
struct LagConfig {
  double lambda_lr = 1e-4;  // Adam step size of lambda, lambda per update (gradient step), finite > 0
};

// The fixed multiplier of PASAC-Penalty.
struct PenaltyConfig {
  double lambda = 1.0;  // lambda of the actor loss (L_r + lambda L_c) / (1 + lambda), finite >= 0, never updated
};

// Longest D delay, updates (the PID keeps that many smoothed Jc values).
inline constexpr int kMaxDDelayUpdates = 100000;

// The learner's settings: its networks, losses, optimiser, replay and multiplier. What a policy drives with besides
// its actor (the shields, the ego's lane-change mode and lag) is not among them: driving_settings.hpp.
struct PasacConfig {
  Algorithm algorithm = Algorithm::kPasacPidLag;  // which learner runs (one of the four algorithms)
  int state_dim = 10;                   // observation width (lc::kStateDim)
  double gamma = 0.99;                  // discount per env step
  double alpha = 0.2;                   // fixed entropy temperature
  double actor_lr = 1e-4;               // Adam step size of the actor
  double critic_lr = 3e-4;              // Adam step size of every critic
  double adam_beta1 = 0.9;              // Adam first-moment decay
  double adam_beta2 = 0.999;            // Adam second-moment decay
  double adam_eps = 1e-8;               // Adam denominator offset
  int batch_size = 256;                 // transitions per gradient step
  std::int64_t buffer_capacity = 1000000;  // replay capacity, transitions
  std::int64_t learning_starts = 10000; // env steps with uniform random actions before learning (trainer)
  double tau = 0.005;                   // Polyak factor: target = (1 - tau) target + tau online
  std::vector<int> actor_hidden{256, 256};   // actor hidden layer widths (ReLU)
  std::vector<int> critic_hidden{256, 256};  // critic hidden layer widths (ReLU)
  double log_std_min = -20.0;           // clamp of the log-std head (hard clamp, as SB3 / the torch reference)
  double log_std_max = 2.0;             // clamp of the log-std head
  double accel_scale = 7.4;             // k in a_c = b + k tanh(u), m/s^2
  double accel_bias = -2.4;             // b in a_c = b + k tanh(u), m/s^2
  bool logprob_includes_scale = true;   // log pi_c includes -log k (true density of a_c, as CleanRL)
  bool normalize_observations = true;   // scale states from [state_low, state_high] to [-1, 1]
  bool critic_action_scaled = true;     // critics see (a_c - b) / k in [-1, 1] instead of raw m/s^2
  bool actor_sees_accel = true;         // the actor sees a_ego (the paper's state); false holds that input at 0
  PhaseInput phase_input = PhaseInput::kNone;  // decision-phase input of the actor and every critic (none: the paper)
  LaneChangeHeadLoss lane_change_head_loss = LaneChangeHeadLoss::kReverseKl;  // the lane-change logits' loss
                                        // (reverse_kl: the paper); training only, the policy file does not carry it
  double action_smoothness_weight = 0.0;  // w of the actor's temporal smoothness term w mean (a(s) - a(s'))^2 over
                                        // the batch's non-terminal transitions, a = b + k tanh(mu) the deterministic
                                        // command, per (m/s^2)^2 >= 0 (0: none, the paper); training only
  PidConfig pid;                        // PID Lagrangian (PASAC-PIDLag; d, lambda_init, lambda_max also PASAC-Lag)
  LagConfig lag;                        // gradient-ascent multiplier (PASAC-Lag only)
  PenaltyConfig penalty;                // fixed multiplier (PASAC-Penalty only)
  int jc_window_episodes = 10;          // Jc = mean cost of this many last finished episodes
  std::uint64_t seed = 1;               // seeds init, action noise and replay sampling

  // Throws std::invalid_argument naming the first field that is out of range or non-finite.
  void validate() const;
  // True for the algorithms with a cost critic and a multiplier: PASAC-PIDLag, PASAC-Lag and PASAC-Penalty.
  bool uses_cost() const { return algorithm != Algorithm::kPasac; }
  // Network input width besides the action: state_dim plus the phase input's width.
  int input_dim() const { return state_dim + phase_input_width(phase_input); }
  // Actor layer sizes {input_dim, actor_hidden..., 4} (mean, log-std, 2 logits).
  std::vector<int> actor_sizes() const;
  // Critic layer sizes {input_dim + 1, critic_hidden..., 2} (one Q per discrete action).
  std::vector<int> critic_sizes() const;
};

}  // namespace lc::agent
