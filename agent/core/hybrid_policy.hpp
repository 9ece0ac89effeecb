// The hybrid policy's heads: squashed-Gaussian acceleration a_c = b + k tanh(u), u ~ N(mu, sigma), and a
// 2-way softmax lane change masked by lane_change_allowed. Pure per-sample math on the actor's output
// rows {mean, log-std, logit keep, logit change}; one column per sample.
#pragma once

#include <algorithm>
#include <cmath>

#include "nn/mlp.hpp"
#include "pasac_config.hpp"
#include "rng.hpp"

namespace lc::agent {

// Row of a_ego in the paper's state order (common/env_types.hpp, kAEgo): the input the actor may be kept from.
inline constexpr int kAccelStateRow = 9;

// Constants of the actor's input and heads (from PasacConfig).
struct HeadConstants {
  double log_std_min = -20.0;            // hard clamp of the log-std head
  double log_std_max = 2.0;              // hard clamp of the log-std head
  double accel_scale = 7.4;              // k, m/s^2
  double accel_bias = -2.4;              // b, m/s^2
  bool logprob_includes_scale = true;    // log pi_c includes -log k
  bool actor_sees_accel = true;          // false: the actor's a_ego input is held at 0
  PhaseInput phase_input = PhaseInput::kNone;  // decision-phase input after the state (none: no such input)
};

// The actor's input from a scaled state matrix (input_dim x n): x itself, or x with the a_ego row zeroed
// (written to scratch) when the actor must not see it.
template <class T>
const nn::Matrix<T>& actor_input(const nn::Matrix<T>& x, const HeadConstants& heads, nn::Matrix<T>& scratch) {
  if (heads.actor_sees_accel || x.rows() <= kAccelStateRow) return x;
  scratch = x;  // same shape on every step: no allocation after the first
  scratch.row(kAccelStateRow).setZero();
  return scratch;
}

// Action sent to the environment.
struct HybridAction {
  double accel_mps2 = 0.0;  // in [b - k, b + k] = [-9.8, 5.0] m/s^2
  int lane_change = 0;      // 0 keep, 1 change
};

inline constexpr double kHalfLog2Pi = 0.91893853320467274178;  // 0.5 log(2 pi)
inline constexpr double kLog2 = 0.69314718055994530942;        // log 2

// Numerically stable softplus(x) = log(1 + exp(x)).
template <class T>
T softplus(T x) {
  return std::max(x, T(0)) + std::log1p(std::exp(-std::abs(x)));
}

// log(1 - tanh(u)^2) computed stably as 2 (log 2 - u - softplus(-2u)).
template <class T>
T log_one_minus_tanh_sq(T u) {
  return T(2) * (T(kLog2) - u - softplus(T(-2) * u));
}

// Per-sample quantities of one policy evaluation, each (1 x batch).
template <class T>
struct PolicySample {
  nn::RowArray<T> mu;          // Gaussian mean of u
  nn::RowArray<T> log_std;     // clamped log-std of u
  nn::RowArray<T> inside;      // 1 where the raw log-std lies inside the clamp (gradient passes), else 0
  nn::RowArray<T> std;         // exp(log_std)
  nn::RowArray<T> eps;         // standard normal noise used (copy)
  nn::RowArray<T> u;           // mu + std * eps
  nn::RowArray<T> tanh_u;      // tanh(u)
  nn::RowArray<T> accel;       // a_c = b + k tanh(u), m/s^2
  nn::RowArray<T> logp_c;      // log pi_c(a_c | s)
  nn::RowArray<T> p0, p1;      // discrete probabilities (keep, change); (1, 0) where not allowed
  nn::RowArray<T> logp0, logp1;  // log-probabilities; 0 where the probability is exactly 0 (p log p := 0)
  nn::RowArray<T> allowed;     // 1 where a lane change is allowed

  // Allocates all rows for this many samples.
  void resize(int batch) {
    for (auto* row : {&mu, &log_std, &inside, &std, &eps, &u, &tanh_u, &accel, &logp_c, &p0, &p1, &logp0, &logp1, &allowed})
      row->resize(batch);
  }
};

// log pi_c of the squashed Gaussian given noise eps, clamped log-std and u = mu + std eps.
template <class T>
T squashed_gaussian_logp(T eps, T log_std, T u, const HeadConstants& heads) {
  T logp = T(-0.5) * eps * eps - log_std - T(kHalfLog2Pi) - log_one_minus_tanh_sq(u);
  if (heads.logprob_includes_scale) logp -= static_cast<T>(std::log(heads.accel_scale));
  return logp;
}

// Evaluates the heads for every column of actor_out (4 x batch) with noise eps and the mask allowed.
template <class T, class Out>
void evaluate_policy(const Eigen::MatrixBase<Out>& actor_out, const nn::RowArray<T>& eps,
                     const nn::RowArray<T>& allowed, const HeadConstants& heads, PolicySample<T>& out) {
  const Eigen::Index batch = actor_out.cols();
  const T lo = static_cast<T>(heads.log_std_min), hi = static_cast<T>(heads.log_std_max);
  const T k = static_cast<T>(heads.accel_scale), b = static_cast<T>(heads.accel_bias);
  for (Eigen::Index i = 0; i < batch; ++i) {
    const T mu = actor_out(0, i);
    const T raw_log_std = actor_out(1, i);
    const T log_std = std::clamp(raw_log_std, lo, hi);
    const T std = std::exp(log_std);
    const T u = mu + std * eps(i);
    const T t = std::tanh(u);
    out.mu(i) = mu;
    out.log_std(i) = log_std;
    out.inside(i) = (raw_log_std >= lo && raw_log_std <= hi) ? T(1) : T(0);
    out.std(i) = std;
    out.eps(i) = eps(i);
    out.u(i) = u;
    out.tanh_u(i) = t;
    out.accel(i) = b + k * t;
    out.logp_c(i) = squashed_gaussian_logp(eps(i), log_std, u, heads);
    out.allowed(i) = allowed(i);
    if (allowed(i) > T(0.5)) {
      const T z0 = actor_out(2, i), z1 = actor_out(3, i);
      const T zmax = std::max(z0, z1);
      const T log_sum = zmax + std::log(std::exp(z0 - zmax) + std::exp(z1 - zmax));
      out.logp0(i) = z0 - log_sum;
      out.logp1(i) = z1 - log_sum;
      out.p0(i) = std::exp(out.logp0(i));
      out.p1(i) = std::exp(out.logp1(i));
    } else {
      out.p0(i) = T(1);
      out.p1(i) = T(0);
      out.logp0(i) = T(0);
      out.logp1(i) = T(0);
    }
  }
}

// Probability of a lane change from the two logits (keep z0, change z1), before the mask: softmax(z)_change.
template <class T>
T change_probability(T z0, T z1) {
  return T(1) / (T(1) + std::exp(z0 - z1));
}

// One action from a single actor output column (4): deterministic a_c = b + k tanh(mu), a_d = argmax
// (masked); stochastic samples u and a_d from rng.
template <class T, class Column>
HybridAction act_from_output(const Eigen::MatrixBase<Column>& out, bool lane_change_allowed, bool deterministic,
                             const HeadConstants& heads, Rng& rng) {
  HybridAction action;
  const double mu = static_cast<double>(out(0));
  const double z0 = static_cast<double>(out(2)), z1 = static_cast<double>(out(3));
  if (deterministic) {
    action.accel_mps2 = heads.accel_bias + heads.accel_scale * std::tanh(mu);
    action.lane_change = (lane_change_allowed && z1 > z0) ? 1 : 0;
  } else {
    const double log_std = std::clamp(static_cast<double>(out(1)), heads.log_std_min, heads.log_std_max);
    const double eps = rng.normal_pair()[0];
    action.accel_mps2 = heads.accel_bias + heads.accel_scale * std::tanh(mu + std::exp(log_std) * eps);
    const double p1 = change_probability(z0, z1);
    const double draw = rng.uniform01();
    action.lane_change = (lane_change_allowed && draw < p1) ? 1 : 0;
  }
  return action;
}

}  // namespace lc::agent
