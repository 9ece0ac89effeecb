// The PASAC / PASAC-PIDLag gradient step (docs/design_choices.md, Agent) on explicit forward/backward passes.
// Templated on the scalar so the same code runs in float (training) and double (gradient checks).
// Buffers are allocated once per batch size: a gradient step at a fixed batch size allocates nothing.
#pragma once

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <vector>

#include "hybrid_policy.hpp"
#include "nn/adam.hpp"
#include "nn/mlp.hpp"
#include "pasac_config.hpp"

namespace lc::agent {

// One minibatch of transitions, one column per sample.
template <class T>
struct Batch {
  nn::Matrix<T> state;        // normalised s, then its phase input if configured, (input_dim x batch)
  nn::Matrix<T> next_state;   // normalised s', then its phase input if configured, (input_dim x batch)
  nn::RowArray<T> accel;      // a_c taken, m/s^2, (1 x batch)
  Eigen::Array<int, 1, Eigen::Dynamic> lane_change;  // a_d taken in {0, 1}, (1 x batch)
  nn::RowArray<T> reward;     // r, (1 x batch)
  nn::RowArray<T> cost;       // c, (1 x batch)
  nn::RowArray<T> terminated; // 1 if s' is terminal (no bootstrap), (1 x batch)
  nn::RowArray<T> allowed;    // lane_change_allowed at s, (1 x batch)
  nn::RowArray<T> next_allowed;  // lane_change_allowed at s', (1 x batch)

  // Allocates every field for this many samples (input_dim: PasacConfig::input_dim()).
  void resize(int input_dim, int batch) {
    state.resize(input_dim, batch);
    next_state.resize(input_dim, batch);
    for (auto* row : {&accel, &reward, &cost, &terminated, &allowed, &next_allowed}) row->resize(batch);
    lane_change.resize(batch);
  }
  // Number of samples.
  int size() const { return static_cast<int>(state.cols()); }
};

// Losses and statistics of the critic part of a step.
struct CriticStats {
  double qf1_loss = 0.0;  // mean (Q1(s,a_c)[a_d] - y)^2
  double qf2_loss = 0.0;  // mean (Q2(s,a_c)[a_d] - y)^2
  double qc_loss = 0.0;   // mean (Qc(s,a_c)[a_d] - y_c)^2 (PIDLag)
  double q1_mean = 0.0;   // mean Q1(s,a_c)[a_d]
  double q2_mean = 0.0;   // mean Q2(s,a_c)[a_d]
  double qc_mean = 0.0;   // mean Qc(s,a_c)[a_d] (PIDLag)
  double target_mean = 0.0;  // mean y
};

// Losses and statistics of the actor part of a step.
struct ActorStats {
  double actor_loss = 0.0;   // (L_r + lambda L_c) / (1 + lambda) + L_smooth
  double loss_r = 0.0;       // L_r
  double loss_c = 0.0;       // L_c (PIDLag)
  double logp_c_mean = 0.0;  // mean log pi_c(a_c|s) (minus the continuous entropy estimate)
  double entropy_d_mean = 0.0;  // mean discrete entropy -sum p log p (0 where masked)
  double std_mean = 0.0;     // mean sigma of u
  double smoothness_loss = 0.0;  // L_smooth = w mean (a(s) - a(s'))^2, terminal s' counting 0
                                 // (agent.action_smoothness_weight; 0 without it)
};

template <class T>
class PasacLearner {
 public:
  using Matrix = nn::Matrix<T>;
  using Vector = nn::Vector<T>;
  using Row = nn::RowArray<T>;

  // Builds the networks (PyTorch default init from rng, targets copied from the online critics).
  PasacLearner(const PasacConfig& config, Rng& init_rng)
      : actor(config.actor_sizes()), q1(config.critic_sizes()), q2(config.critic_sizes()), qc(config.critic_sizes()),
        config_(config) {
    config_.validate();
    heads_.log_std_min = config.log_std_min;
    heads_.log_std_max = config.log_std_max;
    heads_.accel_scale = config.accel_scale;
    heads_.accel_bias = config.accel_bias;
    heads_.logprob_includes_scale = config.logprob_includes_scale;
    heads_.actor_sees_accel = config.actor_sees_accel;
    heads_.phase_input = config.phase_input;
    actor.init_pytorch_default(init_rng);
    q1.init_pytorch_default(init_rng);
    q2.init_pytorch_default(init_rng);
    if (config.uses_cost()) qc.init_pytorch_default(init_rng);
    q1_target = q1;
    q2_target = q2;
    qc_target = qc;
    actor_grad = Vector::Zero(actor.num_params());
    q1_grad = Vector::Zero(q1.num_params());
    q2_grad = Vector::Zero(q2.num_params());
    qc_grad = Vector::Zero(qc.num_params());
    actor_opt = make_adam(actor.num_params(), config.actor_lr);
    q1_opt = make_adam(q1.num_params(), config.critic_lr);
    q2_opt = make_adam(q2.num_params(), config.critic_lr);
    qc_opt = make_adam(qc.num_params(), config.critic_lr);
    reserve(config.batch_size);
  }

  // Allocates the step buffers for this batch size (no-op when already sized).
  void reserve(int batch) {
    if (batch == batch_) return;
    batch_ = batch;
    ws_actor_.resize(actor.sizes(), batch);
    if (config_.action_smoothness_weight > 0) {
      ws_actor_next_.resize(actor.sizes(), batch);
      actor_in_next_.resize(config_.input_dim(), batch);
      smooth_grad_ = Vector::Zero(actor.num_params());
      smooth_mu_.resize(batch);
    }
    ws_q1_.resize(q1.sizes(), batch);  // its hidden deltas serve every critic's backward pass
    ws_q2_.resize(q1.sizes(), batch, false);
    ws_qc_.resize(q1.sizes(), batch, false);
    critic_in_.resize(config_.input_dim() + 1, batch);
    actor_in_.resize(config_.input_dim(), batch);
    critic_in_next_.resize(config_.input_dim() + 1, batch);
    pol_.resize(batch);
    pol_next_.resize(batch);
    for (auto* row : {&target_, &target_cost_, &grad_feat_, &grad_part_}) row->resize(batch);
    for (int t = 0; t < 2; ++t) {
      twin_cols_[t].resize(static_cast<std::size_t>(batch));
      twin_grad_[t].resize(2, batch);
    }
  }

  // Critic losses for this batch; writes q1_grad, q2_grad (and qc_grad for PIDLag). next_noise (1 x batch)
  // is the standard normal noise of a'_c ~ pi(.|s').
  CriticStats compute_critic_grads(const Batch<T>& batch, const Row& next_noise) {
    return critic_pass(batch, next_noise, /*step_each=*/false);
  }

  // The critic half of a gradient step: compute_critic_grads, step_critics and the Polyak update of the
  // critics' targets, each critic stepped and averaged right after its gradient, while that is in cache.
  // Same result as the three calls (the targets are read only before any critic steps).
  CriticStats critic_step(const Batch<T>& batch, const Row& next_noise) {
    return critic_pass(batch, next_noise, /*step_each=*/true);
  }

  // Actor loss for this batch with the current critics; writes actor_grad only (the critics are
  // back-propagated to their action input, no critic weight gradient is formed). noise (1 x batch) is the
  // standard normal noise of a_c ~ pi(.|s); lambda the Lagrange multiplier (ignored by PASAC).
  ActorStats compute_actor_grads(const Batch<T>& batch, const Row& noise, double lambda) {
    reserve(batch.size());
    const int n = batch.size();
    const int sd = config_.input_dim();  // row of the critics' action input
    const bool cost = config_.uses_cost();
    const T alpha = static_cast<T>(config_.alpha);
    const T lam = cost ? static_cast<T>(lambda) : T(0);
    const T w = T(1) / (static_cast<T>(n) * (T(1) + lam));  // d mean((.)/(1+lambda)) / d(per-sample term)
    const bool forward_kl = config_.lane_change_head_loss == LaneChangeHeadLoss::kForwardKl;
    const Matrix& actor_x = policy_then_critics(batch.state, noise, batch.allowed, pol_, critic_in_, q1, q2, qc);
    const bool smooth = config_.action_smoothness_weight > 0;
    const Matrix* next_x = nullptr;  // the actor's input at s' (smoothness term only)
    double smoothness_loss = 0.0;
    if (smooth) {
      next_x = &actor_input(batch.next_state, heads_, actor_in_next_);
      smoothness_loss = smoothness_output_grads(batch, *next_x);
    }
    const Matrix& o1 = ws_q1_.output();
    const Matrix& o2 = ws_q2_.output();
    Matrix& gc = ws_qc_.output_grad();
    Matrix& ga = ws_actor_.output_grad();
    ActorStats stats;
    double sum_r = 0.0, sum_c = 0.0, sum_logp = 0.0, sum_ent = 0.0, sum_std = 0.0;
    int m1 = 0, m2 = 0;  // samples whose gradient reaches Q1 / Q2 (the smaller twin, p_d > 0)
    for (int i = 0; i < n; ++i) {
      const T p[2] = {pol_.p0(i), pol_.p1(i)};
      const T logp[2] = {pol_.logp0(i), pol_.logp1(i)};
      T qmin[2], qcv[2] = {T(0), T(0)}, g1[2], g2[2];  // min(Q1, Q2)_d, Qc_d (PIDLag)
      T lr = alpha * pol_.logp_c(i), lcost = T(0);
      for (int d = 0; d < 2; ++d) {
        const bool first_is_min = o1(d, i) <= o2(d, i);
        qmin[d] = first_is_min ? o1(d, i) : o2(d, i);
        lr += p[d] * (alpha * logp[d] - qmin[d]);
        // dLoss/dQ: -w p_d on the smaller twin, w lambda p_d on the cost critic.
        g1[d] = first_is_min ? -w * p[d] : T(0);
        g2[d] = first_is_min ? T(0) : -w * p[d];
        if (cost) {
          qcv[d] = ws_qc_.output()(d, i);
          lcost += p[d] * qcv[d];
          gc(d, i) = w * lam * p[d];
        }
      }
      if (g1[0] != T(0) || g1[1] != T(0)) {
        twin_cols_[0][static_cast<std::size_t>(m1)] = i;
        twin_grad_[0](0, m1) = g1[0];
        twin_grad_[0](1, m1) = g1[1];
        ++m1;
      }
      if (g2[0] != T(0) || g2[1] != T(0)) {
        twin_cols_[1][static_cast<std::size_t>(m2)] = i;
        twin_grad_[1](0, m2) = g2[0];
        twin_grad_[1](1, m2) = g2[1];
        ++m2;
      }
      sum_r += static_cast<double>(lr);
      sum_c += static_cast<double>(lcost);
      sum_logp += static_cast<double>(pol_.logp_c(i));
      sum_ent -= static_cast<double>(p[0] * logp[0] + p[1] * logp[1]);
      sum_std += static_cast<double>(pol_.std(i));
      // Logit gradients, zero where masked. reverse_kl: p_k (h_k - sum_d p_d h_d), h_d = alpha log p_d - v_d.
      // forward_kl: alpha (p_k - q_k), q = softmax(v / alpha) held fixed. v_d = min Q_d - lambda Qc_d.
      const bool free = pol_.allowed(i) > T(0.5);
      if (forward_kl) {
        const T q_change = change_probability((qmin[0] - lam * qcv[0]) / alpha, (qmin[1] - lam * qcv[1]) / alpha);
        ga(2, i) = free ? w * alpha * (p[0] - (T(1) - q_change)) : T(0);
        ga(3, i) = free ? w * alpha * (p[1] - q_change) : T(0);
      } else {
        T h[2];
        for (int d = 0; d < 2; ++d) {
          h[d] = alpha * logp[d] - qmin[d];
          if (cost) h[d] += lam * qcv[d];
        }
        const T mean_h = p[0] * h[0] + p[1] * h[1];
        ga(2, i) = free ? w * p[0] * (h[0] - mean_h) : T(0);
        ga(3, i) = free ? w * p[1] * (h[1] - mean_h) : T(0);
      }
    }
    // Back-propagate the critics to their action row only; each twin only over the samples where it is
    // the minimum (with masked samples, usually one twin per sample).
    grad_feat_.setZero();
    q1.backward_input_row_columns(ws_q1_, twin_cols_[0].data(), m1, twin_grad_[0].data(), ws_q1_, sd, grad_feat_);
    q2.backward_input_row_columns(ws_q2_, twin_cols_[1].data(), m2, twin_grad_[1].data(), ws_q1_, sd, grad_feat_);
    if (cost) {
      qc.backward_input_row(ws_qc_, sd, grad_part_, &ws_q1_);
      grad_feat_ += grad_part_;
    }
    const T feat_scale = config_.critic_action_scaled ? T(1) : static_cast<T>(config_.accel_scale);
    for (int i = 0; i < n; ++i) {
      const T t = pol_.tanh_u(i);
      // d(per-sample loss)/du: through the critics' action input and the squash term -log(1 - tanh^2 u).
      const T du = grad_feat_(i) * feat_scale * (T(1) - t * t) + w * alpha * T(2) * t;
      ga(0, i) = du + (smooth ? smooth_mu_(i) : T(0));
      ga(1, i) = pol_.inside(i) * (-w * alpha + du * pol_.std(i) * pol_.eps(i));
    }
    actor.backward_params(actor_x, ws_actor_, actor_grad);
    if (smooth) {
      actor.backward_params(*next_x, ws_actor_next_, smooth_grad_);
      actor_grad += smooth_grad_;
    }
    const double inv_n = 1.0 / n;
    stats.loss_r = sum_r * inv_n;
    stats.loss_c = sum_c * inv_n;
    stats.smoothness_loss = smoothness_loss;
    stats.actor_loss =
        (stats.loss_r + static_cast<double>(lam) * stats.loss_c) / (1.0 + static_cast<double>(lam)) + smoothness_loss;
    stats.logp_c_mean = sum_logp * inv_n;
    stats.entropy_d_mean = sum_ent * inv_n;
    stats.std_mean = sum_std * inv_n;
    return stats;
  }

  // Adam step of every critic from its gradient.
  void step_critics() {
    q1_opt.step(q1.params(), q1_grad);
    q2_opt.step(q2.params(), q2_grad);
    if (config_.uses_cost()) qc_opt.step(qc.params(), qc_grad);
  }
  // Adam step of the actor from its gradient.
  void step_actor() { actor_opt.step(actor.params(), actor_grad); }
  // Polyak averaging: target = (1 - tau) target + tau online.
  void update_targets() {
    const T tau = static_cast<T>(config_.tau), keep = static_cast<T>(1.0 - config_.tau);
    polyak(q1_target, q1, keep, tau);
    polyak(q2_target, q2, keep, tau);
    if (config_.uses_cost()) polyak(qc_target, qc, keep, tau);
  }

  // y of the last critic step, (1 x batch).
  const Row& critic_target() const { return target_; }
  // y_c of the last critic step, (1 x batch) (PIDLag).
  const Row& cost_target() const { return target_cost_; }
  // Policy at s' of the last critic step.
  const PolicySample<T>& next_policy() const { return pol_next_; }
  // Policy at s of the last actor step.
  const PolicySample<T>& policy() const { return pol_; }

  // Configuration the learner was built with.
  const PasacConfig& config() const { return config_; }
  // Head constants (clamp, squash).
  const HeadConstants& heads() const { return heads_; }

  nn::Mlp<T> actor;                  // s -> {mean, log-std, logit keep, logit change}
  nn::Mlp<T> q1, q2;                 // twin reward critics (s, a_c) -> Q per discrete action
  nn::Mlp<T> qc;                     // cost critic (PIDLag; unused by PASAC)
  nn::Mlp<T> q1_target, q2_target, qc_target;  // Polyak targets
  Vector actor_grad, q1_grad, q2_grad, qc_grad;  // gradients, same layout as the parameters
  nn::Adam<T> actor_opt, q1_opt, q2_opt, qc_opt;  // optimiser states

 private:
  nn::Adam<T> make_adam(Eigen::Index params, double lr) const {
    return nn::Adam<T>(params, lr, config_.adam_beta1, config_.adam_beta2, config_.adam_eps);
  }
  // target = keep target + tau online, parameter by parameter.
  static void polyak(nn::Mlp<T>& target, const nn::Mlp<T>& online, T keep, T tau) {
    if constexpr (std::is_same_v<T, float>) {
      nn::kernels::polyak(target.params().data(), online.params().data(), target.num_params(), keep, tau);
    } else {
      target.params() = keep * target.params() + tau * online.params();
    }
  }
  // The actor at state (a sample with this noise and mask into pol), then c1, c2 (and cc for PIDLag) at
  // [state; the sample's action feature] (written to critic_input) into ws_q1_, ws_q2_, ws_qc_. Returns
  // the actor's input.
  const Matrix& policy_then_critics(const Matrix& state, const Row& noise, const Row& allowed, PolicySample<T>& pol,
                                    Matrix& critic_input, const nn::Mlp<T>& c1, const nn::Mlp<T>& c2,
                                    const nn::Mlp<T>& cc) {
    const Matrix& actor_x = actor_input(state, heads_, actor_in_);
    actor.forward(actor_x, ws_actor_);
    evaluate_policy(ws_actor_.output(), noise, allowed, heads_, pol);
    critic_input.topRows(config_.input_dim()) = state;
    write_action_feature(pol, critic_input);
    c1.forward(critic_input, ws_q1_);
    c2.forward(critic_input, ws_q2_);
    if (config_.uses_cost()) cc.forward(critic_input, ws_qc_);
    return actor_x;
  }
  // The temporal smoothness term L_smooth = (w / n) sum_i (1 - done_i) (a_i - a'_i)^2, a = k tanh(mu) (+ b, which
  // cancels) the deterministic command at s (ws_actor_, already forward) and at s' (forwarded here from next_x into
  // ws_actor_next_). Writes dL/dmu(s) into smooth_mu_ (1 x n) and dL/d(output at s') into ws_actor_next_'s output
  // gradient (only the mean row is non-zero); returns L_smooth.
  double smoothness_output_grads(const Batch<T>& batch, const Matrix& next_x) {
    const int n = batch.size();
    actor.forward(next_x, ws_actor_next_);
    const Matrix& out = ws_actor_.output();
    const Matrix& out_next = ws_actor_next_.output();
    Matrix& g_next = ws_actor_next_.output_grad();
    g_next.setZero();
    const T k = static_cast<T>(config_.accel_scale);
    const T w = static_cast<T>(config_.action_smoothness_weight);
    const T two_w_over_n = T(2) * w / static_cast<T>(n);
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const T t = std::tanh(out(0, i)), t_next = std::tanh(out_next(0, i));
      const T live = T(1) - batch.terminated(i);
      const T diff = live * k * (t - t_next);  // a(s) - a(s'), m/s^2 (0 when s' is terminal)
      sum += static_cast<double>(diff * diff);
      smooth_mu_(i) = two_w_over_n * diff * k * (T(1) - t * t);
      g_next(0, i) = -two_w_over_n * diff * k * (T(1) - t_next * t_next);
    }
    return static_cast<double>(w) * sum / n;
  }
  // Writes the critic action input row from a policy sample: tanh(u) = (a_c - b)/k if scaled, else a_c.
  void write_action_feature(const PolicySample<T>& pol, Matrix& input) const {
    const int row = config_.input_dim();
    if (config_.critic_action_scaled) input.row(row) = pol.tanh_u.matrix();
    else input.row(row) = pol.accel.matrix();
  }
  // Targets, then each critic's regression; with step_each each critic takes its Adam step and moves its
  // target right after its gradient.
  CriticStats critic_pass(const Batch<T>& batch, const Row& next_noise, bool step_each) {
    reserve(batch.size());
    const int n = batch.size();
    const int sd = config_.input_dim();  // row of the critics' action input
    const T alpha = static_cast<T>(config_.alpha), gamma = static_cast<T>(config_.gamma);
    const bool cost = config_.uses_cost();
    // Targets: a' ~ pi(.|s'), exact expectation over the discrete action, mask at s'. The target critics
    // borrow the online critics' workspaces (only their outputs are kept), keeping the working set small.
    policy_then_critics(batch.next_state, next_noise, batch.next_allowed, pol_next_, critic_in_next_, q1_target,
                        q2_target, qc_target);
    const Matrix& t1 = ws_q1_.output();
    const Matrix& t2 = ws_q2_.output();
    const Matrix& tc = ws_qc_.output();
    for (int i = 0; i < n; ++i) {
      const T m0 = std::min(t1(0, i), t2(0, i)), m1 = std::min(t1(1, i), t2(1, i));
      const T v = pol_next_.p0(i) * (m0 - alpha * pol_next_.logp0(i)) + pol_next_.p1(i) * (m1 - alpha * pol_next_.logp1(i)) -
                  alpha * pol_next_.logp_c(i);
      const T not_done = T(1) - batch.terminated(i);
      target_(i) = batch.reward(i) + gamma * not_done * v;
      if (cost) {
        target_cost_(i) = batch.cost(i) + gamma * not_done * (pol_next_.p0(i) * tc(0, i) + pol_next_.p1(i) * tc(1, i));
      }
    }
    // Online critics at (s, a_c) taken.
    critic_in_.topRows(sd) = batch.state;
    if (config_.critic_action_scaled)
      critic_in_.row(sd) = ((batch.accel - static_cast<T>(config_.accel_bias)) / static_cast<T>(config_.accel_scale)).matrix();
    else
      critic_in_.row(sd) = batch.accel.matrix();
    CriticStats stats;
    stats.target_mean = static_cast<double>(target_.mean());
    const T tau = static_cast<T>(config_.tau), keep = static_cast<T>(1.0 - config_.tau);
    critic_regression(q1, ws_q1_, batch, target_, q1_grad, stats.qf1_loss, stats.q1_mean);
    if (step_each) q1_opt.step_with_polyak(q1.params(), q1_grad, q1_target.params(), keep, tau);
    critic_regression(q2, ws_q2_, batch, target_, q2_grad, stats.qf2_loss, stats.q2_mean);
    if (step_each) q2_opt.step_with_polyak(q2.params(), q2_grad, q2_target.params(), keep, tau);
    if (cost) {
      critic_regression(qc, ws_qc_, batch, target_cost_, qc_grad, stats.qc_loss, stats.qc_mean);
      if (step_each) qc_opt.step_with_polyak(qc.params(), qc_grad, qc_target.params(), keep, tau);
    }
    return stats;
  }
  // MSE regression of critic[a_d] on target over critic_in_; writes grad, loss and mean Q.
  void critic_regression(const nn::Mlp<T>& net, nn::MlpWorkspace<T>& ws, const Batch<T>& batch, const Row& target,
                         Vector& grad, double& loss, double& q_mean) {
    net.forward(critic_in_, ws);
    const int n = batch.size();
    const Matrix& q = ws.output();
    Matrix& g = ws.output_grad();
    const T scale = T(2) / static_cast<T>(n);
    double sum_sq = 0.0, sum_q = 0.0;
    for (int i = 0; i < n; ++i) {
      const int a = batch.lane_change(i);
      const T err = q(a, i) - target(i);
      sum_sq += static_cast<double>(err * err);
      sum_q += static_cast<double>(q(a, i));
      g(a, i) = scale * err;
      g(1 - a, i) = T(0);
    }
    loss = sum_sq / n;
    q_mean = sum_q / n;
    net.backward_params(critic_in_, ws, grad, &ws_q1_);
  }

  PasacConfig config_;    // settings
  HeadConstants heads_;   // clamp and squash constants
  int batch_ = 0;         // batch size the buffers hold
  nn::MlpWorkspace<T> ws_actor_;               // actor at s' (critic step), then at s (actor step)
  nn::MlpWorkspace<T> ws_q1_, ws_q2_, ws_qc_;  // target critics at s', online critics (critic step, actor step)
  Matrix critic_in_;       // [s; phase; action feature], (input_dim+1 x batch)
  Matrix critic_in_next_;  // [s'; phase; action feature of a'], (input_dim+1 x batch)
  PolicySample<T> pol_, pol_next_;  // policy at s and at s'
  Matrix actor_in_;        // the actor's input when it must not see a_ego, (input_dim x batch)
  nn::MlpWorkspace<T> ws_actor_next_;  // actor at s' in the actor step (smoothness term only)
  Matrix actor_in_next_;   // the actor's input at s' when it must not see a_ego, (input_dim x batch)
  Vector smooth_grad_;     // the smoothness term's gradient through the actor at s', (num_params)
  Row smooth_mu_;          // dL_smooth/dmu at s, (1 x batch)
  Row target_;             // y, (1 x batch)
  Row target_cost_;        // y_c, (1 x batch)
  Row grad_feat_;          // dLoss/d(critic action input), (1 x batch)
  Row grad_part_;          // one critic's share of grad_feat_, (1 x batch)
  std::vector<int> twin_cols_[2];  // samples whose actor gradient reaches Q1 / Q2, (<= batch)
  Matrix twin_grad_[2];            // their dLoss/dQ, packed, (2 x batch)
};

}  // namespace lc::agent
