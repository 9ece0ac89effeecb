#include "pasac_config.hpp"

#include <cmath>
#include <stdexcept>

namespace lc::agent {

Algorithm parse_algorithm(const std::string& name) {
  if (name == "pasac") return Algorithm::kPasac;
  if (name == "pasac_pidlag" || name == "pasac-pidlag") return Algorithm::kPasacPidLag;
  if (name == "pasac_lag" || name == "pasac-lag") return Algorithm::kPasacLag;
  if (name == "pasac_penalty" || name == "pasac-penalty") return Algorithm::kPasacPenalty;
  throw std::invalid_argument("unknown algorithm '" + name +
                              "' (expected pasac, pasac_pidlag, pasac_lag or pasac_penalty)");
}

std::string algorithm_name(Algorithm algorithm) {
  switch (algorithm) {
    case Algorithm::kPasac: return "pasac";
    case Algorithm::kPasacPidLag: return "pasac_pidlag";
    case Algorithm::kPasacLag: return "pasac_lag";
    case Algorithm::kPasacPenalty: return "pasac_penalty";
  }
  return "unknown";
}

PidForm parse_pid_form(const std::string& name) {
  if (name == "positional") return PidForm::kPositional;
  if (name == "incremental") return PidForm::kIncremental;
  throw std::invalid_argument("unknown pid_form '" + name + "' (expected positional or incremental)");
}

std::string pid_form_name(PidForm form) { return form == PidForm::kPositional ? "positional" : "incremental"; }

PhaseInput parse_phase_input(const std::string& name) {
  if (name == "none") return PhaseInput::kNone;
  if (name == "mask") return PhaseInput::kMask;
  if (name == "countdown") return PhaseInput::kCountdown;
  throw std::invalid_argument("unknown phase_input '" + name + "' (expected none, mask or countdown)");
}

std::string phase_input_name(PhaseInput phase) {
  switch (phase) {
    case PhaseInput::kNone: return "none";
    case PhaseInput::kMask: return "mask";
    case PhaseInput::kCountdown: return "countdown";
  }
  return "unknown";
}

int phase_input_width(PhaseInput phase) { return phase == PhaseInput::kNone ? 0 : 1; }

double phase_feature(PhaseInput phase, int steps_to_decision) {
  if (steps_to_decision < 0 || steps_to_decision >= kDecisionPeriodSteps)
    throw std::invalid_argument("steps_to_decision " + std::to_string(steps_to_decision) + " is outside [0, " +
                                std::to_string(kDecisionPeriodSteps - 1) + "]");
  if (phase == PhaseInput::kMask) return steps_to_decision == 0 ? 1.0 : 0.0;
  if (phase == PhaseInput::kCountdown) return static_cast<double>(steps_to_decision) / kDecisionPeriodSteps;
  return 0.0;
}

LaneChangeHeadLoss parse_lane_change_head_loss(const std::string& name) {
  if (name == "reverse_kl") return LaneChangeHeadLoss::kReverseKl;
  if (name == "forward_kl") return LaneChangeHeadLoss::kForwardKl;
  throw std::invalid_argument("unknown lane_change_head_loss '" + name + "' (expected reverse_kl or forward_kl)");
}

std::string lane_change_head_loss_name(LaneChangeHeadLoss loss) {
  switch (loss) {
    case LaneChangeHeadLoss::kReverseKl: return "reverse_kl";
    case LaneChangeHeadLoss::kForwardKl: return "forward_kl";
  }
  return "unknown";
}

namespace {
void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("invalid PasacConfig: " + what);
}
bool finite(double x) { return std::isfinite(x); }
}  // namespace

void PasacConfig::validate() const {
  require(algorithm == Algorithm::kPasac || algorithm == Algorithm::kPasacPidLag || algorithm == Algorithm::kPasacLag ||
              algorithm == Algorithm::kPasacPenalty,
          "algorithm unknown");
  require(state_dim > 0, "state_dim must be > 0");
  require(finite(gamma) && gamma >= 0 && gamma <= 1, "gamma must be in [0, 1]");
  require(finite(alpha) && alpha >= 0, "alpha must be finite and >= 0");
  require(finite(actor_lr) && actor_lr > 0, "actor_lr must be finite and > 0");
  require(finite(critic_lr) && critic_lr > 0, "critic_lr must be finite and > 0");
  require(finite(adam_beta1) && adam_beta1 >= 0 && adam_beta1 < 1, "adam_beta1 must be in [0, 1)");
  require(finite(adam_beta2) && adam_beta2 >= 0 && adam_beta2 < 1, "adam_beta2 must be in [0, 1)");
  require(finite(adam_eps) && adam_eps > 0, "adam_eps must be finite and > 0");
  require(batch_size > 0, "batch_size must be > 0");
  require(buffer_capacity > 0, "buffer_capacity must be > 0");
  require(learning_starts >= 0, "learning_starts must be >= 0");
  require(finite(tau) && tau >= 0 && tau <= 1, "tau must be in [0, 1]");
  require(!actor_hidden.empty(), "actor_hidden must list at least one layer");
  require(!critic_hidden.empty(), "critic_hidden must list at least one layer");
  for (int h : actor_hidden) require(h > 0, "actor_hidden widths must be > 0");
  for (int h : critic_hidden) require(h > 0, "critic_hidden widths must be > 0");
  require(finite(log_std_min) && finite(log_std_max) && log_std_min < log_std_max,
          "log_std_min must be < log_std_max (both finite)");
  require(finite(accel_scale) && accel_scale > 0, "accel_scale must be finite and > 0");
  require(finite(accel_bias), "accel_bias must be finite");
  require(finite(pid.kp) && pid.kp >= 0, "pid.kp must be finite and >= 0");
  require(finite(pid.ki) && pid.ki >= 0, "pid.ki must be finite and >= 0");
  require(finite(pid.kd) && pid.kd >= 0, "pid.kd must be finite and >= 0");
  require(finite(pid.cost_limit) && pid.cost_limit >= 0, "pid.cost_limit must be finite and >= 0");
  require(finite(pid.lambda_init) && pid.lambda_init >= 0, "pid.lambda_init must be finite and >= 0");
  require(!std::isnan(pid.lambda_max) && pid.lambda_max >= 0,
          "pid.lambda_max must be a number >= 0 (inf: unbounded), got " + std::to_string(pid.lambda_max));
  require(pid.lambda_max >= pid.lambda_init, "pid.lambda_max (" + std::to_string(pid.lambda_max) +
                                                 ") must be >= pid.lambda_init (" + std::to_string(pid.lambda_init) + ")");
  require(finite(lag.lambda_lr) && lag.lambda_lr > 0,
          "lag.lambda_lr must be a finite number > 0, got " + std::to_string(lag.lambda_lr));
  require(finite(penalty.lambda) && penalty.lambda >= 0,
          "penalty.lambda must be a finite number >= 0, got " + std::to_string(penalty.lambda));
  require(pid.form == PidForm::kPositional || pid.form == PidForm::kIncremental, "pid.form unknown");
  require(finite(pid.delta_p_ema_alpha) && pid.delta_p_ema_alpha >= 0 && pid.delta_p_ema_alpha < 1,
          "pid.delta_p_ema_alpha must be in [0, 1)");
  require(finite(pid.delta_d_ema_alpha) && pid.delta_d_ema_alpha >= 0 && pid.delta_d_ema_alpha < 1,
          "pid.delta_d_ema_alpha must be in [0, 1)");
  require(pid.d_delay_updates >= 1 && pid.d_delay_updates <= kMaxDDelayUpdates,
          "pid.d_delay_updates must be in [1, " + std::to_string(kMaxDDelayUpdates) + "]");
  require(phase_input == PhaseInput::kNone || phase_input == PhaseInput::kMask || phase_input == PhaseInput::kCountdown,
          "phase_input unknown");
  require(lane_change_head_loss == LaneChangeHeadLoss::kReverseKl ||
              lane_change_head_loss == LaneChangeHeadLoss::kForwardKl,
          "lane_change_head_loss unknown");
  require(finite(action_smoothness_weight) && action_smoothness_weight >= 0,
          "action_smoothness_weight must be a finite number >= 0");
  require(jc_window_episodes > 0, "jc_window_episodes must be > 0");
}

std::vector<int> PasacConfig::actor_sizes() const {
  std::vector<int> sizes{input_dim()};
  sizes.insert(sizes.end(), actor_hidden.begin(), actor_hidden.end());
  sizes.push_back(4);
  return sizes;
}

std::vector<int> PasacConfig::critic_sizes() const {
  std::vector<int> sizes{input_dim() + 1};
  sizes.insert(sizes.end(), critic_hidden.begin(), critic_hidden.end());
  sizes.push_back(2);
  return sizes;
}

}  // namespace lc::agent
