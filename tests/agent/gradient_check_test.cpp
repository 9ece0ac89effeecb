// Finite-difference checks (double precision) of every loss w.r.t. every parameter group.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <functional>
#include <ostream>
#include <string>

#include "batch_fixture.hpp"

namespace lc::agent {
namespace {

using Learner = PasacLearner<double>;

// Compares the analytic gradient of loss() w.r.t. params[first, last) with central differences.
void expect_gradient_matches(nn::Vector<double>& params, const nn::Vector<double>& analytic, Eigen::Index first,
                             Eigen::Index last, const std::function<double()>& loss, const std::string& group) {
  ASSERT_GT(last, first) << group;
  const double h = 1e-6;
  double max_abs = 0.0;
  for (Eigen::Index i = first; i < last; ++i) {
    const double saved = params(i);
    params(i) = saved + h;
    const double up = loss();
    params(i) = saved - h;
    const double down = loss();
    params(i) = saved;
    const double numeric = (up - down) / (2 * h);
    max_abs = std::max(max_abs, std::abs(numeric));
    EXPECT_NEAR(analytic(i), numeric, 1e-6 + 1e-5 * std::abs(numeric)) << group << " parameter " << i;
  }
  EXPECT_GT(max_abs, 1e-8) << group << ": gradient is identically zero, the check would be vacuous";
}

struct Case {
  Algorithm algorithm;
  bool critic_action_scaled;
  PhaseInput phase_input = PhaseInput::kNone;  // countdown: one more network input
};

// Readable test parameter in gtest output.
void PrintTo(const Case& c, std::ostream* os) {
  *os << algorithm_name(c.algorithm) << (c.critic_action_scaled ? " scaled action" : " raw action") << " phase "
      << phase_input_name(c.phase_input);
}

class GradientCheck : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    config = test::small_config(GetParam().algorithm, GetParam().critic_action_scaled);
    config.phase_input = GetParam().phase_input;
    // With the 11-wide input, seed 11 leaves a last-layer hidden unit of the actor off on this batch, so some
    // output weights have no gradient at all and their checks would be vacuous; seed 13 does not.
    Rng init(GetParam().phase_input == PhaseInput::kNone ? 11 : 13);
    learner = std::make_unique<Learner>(config, init);
    // Make the targets differ from the online critics, as they do after training starts.
    Rng perturb(5);
    for (auto* net : {&learner->q1_target, &learner->q2_target, &learner->qc_target})
      for (Eigen::Index i = 0; i < net->num_params(); ++i) net->params()(i) += 0.1 * perturb.normal_pair()[0];
    Rng data(3);
    batch = test::random_batch<double>(config.input_dim(), config.batch_size, data);
    for (int j = 0; j < batch.size() && config.input_dim() > config.state_dim; ++j) {
      batch.state(config.state_dim, j) = phase_feature(config.phase_input, j % kDecisionPeriodSteps);
      batch.next_state(config.state_dim, j) = phase_feature(config.phase_input, (j + 1) % kDecisionPeriodSteps);
    }
    // Shift the log-std head so that the upper clamp falls between samples: some clamped, some not.
    nn::MlpWorkspace<double> ws;
    ws.resize(learner->actor.sizes(), batch.size());
    learner->actor.forward(batch.state, ws);
    std::vector<double> raw(static_cast<std::size_t>(batch.size()));
    for (int i = 0; i < batch.size(); ++i) raw[static_cast<std::size_t>(i)] = ws.output()(1, i);
    std::sort(raw.begin(), raw.end());
    const double between = 0.5 * (raw[3] + raw[4]);
    learner->actor.bias(learner->actor.num_layers() - 1)(1) += config.log_std_max - between;
    noise = test::noise_row<double>(config.batch_size, data);
    next_noise = test::noise_row<double>(config.batch_size, data);
  }
  PasacConfig config;
  std::unique_ptr<Learner> learner;
  Batch<double> batch;
  nn::RowArray<double> noise, next_noise;
  const double lambda = 0.7;
};

TEST_P(GradientCheck, RewardAndCostCriticLosses) {
  Learner& L = *learner;
  L.compute_critic_grads(batch, next_noise);
  const nn::Vector<double> g1 = L.q1_grad, g2 = L.q2_grad, gc = L.qc_grad;
  auto qf1 = [&] { return L.compute_critic_grads(batch, next_noise).qf1_loss; };
  auto qf2 = [&] { return L.compute_critic_grads(batch, next_noise).qf2_loss; };
  auto qfc = [&] { return L.compute_critic_grads(batch, next_noise).qc_loss; };
  for (int l = 0; l < L.q1.num_layers(); ++l) {
    const std::string layer = " layer " + std::to_string(l);
    const auto w = L.q1.weight_offset(l), b = L.q1.bias_offset(l), end = b + L.q1.sizes()[l + 1];
    expect_gradient_matches(L.q1.params(), g1, w, b, qf1, "qf1 weight" + layer);
    expect_gradient_matches(L.q1.params(), g1, b, end, qf1, "qf1 bias" + layer);
    expect_gradient_matches(L.q2.params(), g2, w, end, qf2, "qf2" + layer);
    if (config.uses_cost()) expect_gradient_matches(L.qc.params(), gc, w, end, qfc, "qc" + layer);
  }
}

TEST_P(GradientCheck, ActorLossThroughBothHeadsAndMask) {
  Learner& L = *learner;
  L.compute_actor_grads(batch, noise, lambda);
  const nn::Vector<double> ga = L.actor_grad;
  // The narrow clamp must be active for some samples and inactive for others, with no sample on its edge.
  const auto& pol = L.policy();
  int clamped = 0, free = 0;
  for (int i = 0; i < config.batch_size; ++i) {
    (pol.inside(i) > 0.5 ? free : clamped) += 1;
  }
  ASSERT_GT(clamped, 0) << "no sample hits the log-std clamp";
  ASSERT_GT(free, 0) << "every sample hits the log-std clamp";
  auto loss = [&] { return L.compute_actor_grads(batch, noise, lambda).actor_loss; };
  const int last = L.actor.num_layers() - 1;
  for (int l = 0; l < last; ++l) {
    const auto w = L.actor.weight_offset(l), end = L.actor.bias_offset(l) + L.actor.sizes()[l + 1];
    expect_gradient_matches(L.actor.params(), ga, w, end, loss, "actor hidden layer " + std::to_string(l));
  }
  // Output layer, one head (row) at a time: weights are column-major (4 x in), bias after them.
  const char* heads[4] = {"mean head", "log-std head", "keep logit", "change logit"};
  const int in = L.actor.sizes()[last];
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < in; ++col) {
      const auto index = L.actor.weight_offset(last) + col * 4 + row;
      expect_gradient_matches(L.actor.params(), ga, index, index + 1, loss, std::string(heads[row]) + " weight");
    }
    const auto bias = L.actor.bias_offset(last) + row;
    expect_gradient_matches(L.actor.params(), ga, bias, bias + 1, loss, std::string(heads[row]) + " bias");
  }
}

TEST_P(GradientCheck, MaskedSamplesGiveNoLogitGradient) {
  Learner& L = *learner;
  batch.allowed.setZero();
  L.compute_actor_grads(batch, noise, lambda);
  const int last = L.actor.num_layers() - 1;
  const auto bias = L.actor.bias_offset(last);
  EXPECT_EQ(L.actor_grad(bias + 2), 0.0);
  EXPECT_EQ(L.actor_grad(bias + 3), 0.0);
  EXPECT_NE(L.actor_grad(bias + 0), 0.0);
}

// A learner with the fixture's networks and this config (same shapes).
std::unique_ptr<Learner> copy_with(const PasacConfig& c, const Learner& from) {
  Rng init(1);
  auto to = std::make_unique<Learner>(c, init);
  to->actor.params() = from.actor.params();
  to->q1.params() = from.q1.params();
  to->q2.params() = from.q2.params();
  to->qc.params() = from.qc.params();
  return to;
}

// A learner with the fixture's networks and the forward-KL lane-change head.
std::unique_ptr<Learner> forward_kl_copy(const PasacConfig& config, const Learner& from) {
  PasacConfig c = config;
  c.lane_change_head_loss = LaneChangeHeadLoss::kForwardKl;
  return copy_with(c, from);
}

// The soft-greedy target q_change = softmax(v / alpha)_1, v_d = min_j Q_j(s, a_c)_d - lambda Qc_d, of sample i,
// from the critics run here on the policy's own action.
double change_target(const Learner& L, const Batch<double>& batch, int i, double lambda) {
  const PasacConfig& c = L.config();
  nn::Matrix<double> x(c.input_dim() + 1, 1);
  x.topRows(c.input_dim()) = batch.state.col(i);
  x(c.input_dim(), 0) = c.critic_action_scaled ? L.policy().tanh_u(i) : L.policy().accel(i);
  double v[2] = {0.0, 0.0};
  nn::MlpWorkspace<double> ws;
  ws.resize(L.q1.sizes(), 1);
  L.q1.forward(x, ws);
  const nn::Matrix<double> o1 = ws.output();
  L.q2.forward(x, ws);
  const nn::Matrix<double> o2 = ws.output();
  for (int d = 0; d < 2; ++d) v[d] = std::min(o1(d, 0), o2(d, 0));
  if (c.uses_cost()) {
    L.qc.forward(x, ws);
    for (int d = 0; d < 2; ++d) v[d] -= lambda * ws.output()(d, 0);
  }
  return 1.0 / (1.0 + std::exp((v[0] - v[1]) / c.alpha));
}

TEST_P(GradientCheck, ForwardKlHeadGivesTheLogitsAlphaTimesPMinusQAndLeavesTheRest) {
  Learner& L = *learner;
  L.compute_actor_grads(batch, noise, lambda);
  const nn::Vector<double> reverse = L.actor_grad;
  auto F = forward_kl_copy(config, L);
  const ActorStats fs = F->compute_actor_grads(batch, noise, lambda);
  const nn::Vector<double>& forward = F->actor_grad;
  EXPECT_EQ(fs.actor_loss, L.compute_actor_grads(batch, noise, lambda).actor_loss) << "the reported loss changed";
  const int last = L.actor.num_layers() - 1;
  const int in = L.actor.sizes()[last];
  // The mean and log-std heads' output weights and biases get the same gradient in both modes.
  for (int row = 0; row < 2; ++row) {
    for (int col = 0; col < in; ++col) {
      const auto index = L.actor.weight_offset(last) + col * 4 + row;
      EXPECT_EQ(forward(index), reverse(index)) << "head row " << row << " weight " << col;
    }
    EXPECT_EQ(forward(L.actor.bias_offset(last) + row), reverse(L.actor.bias_offset(last) + row)) << "head row " << row;
  }
  // The logit biases: sum over the allowed samples of alpha (p_k - q_k) / (n (1 + lambda)).
  const double lam = config.uses_cost() ? lambda : 0.0;
  const double w = 1.0 / (config.batch_size * (1.0 + lam));
  double keep = 0.0, change = 0.0;
  int allowed = 0;
  for (int i = 0; i < config.batch_size; ++i) {
    if (batch.allowed(i) < 0.5) continue;
    ++allowed;
    const double q = change_target(*F, batch, i, lam);
    keep += w * config.alpha * (F->policy().p0(i) - (1.0 - q));
    change += w * config.alpha * (F->policy().p1(i) - q);
  }
  ASSERT_GT(allowed, 0);
  const auto bias = L.actor.bias_offset(last);
  EXPECT_NEAR(forward(bias + 2), keep, 1e-12);
  EXPECT_NEAR(forward(bias + 3), change, 1e-12);
  EXPECT_GT(std::abs(change), 1e-6) << "a vacuous check: p equals q on this batch";
  EXPECT_NE(forward(bias + 3), reverse(bias + 3));
  // Masked samples give no logit gradient in this mode either.
  batch.allowed.setZero();
  F->compute_actor_grads(batch, noise, lambda);
  EXPECT_EQ(F->actor_grad(bias + 2), 0.0);
  EXPECT_EQ(F->actor_grad(bias + 3), 0.0);
}

TEST_P(GradientCheck, ASaturatedHeadTheCriticsDisagreeWithMovesOnlyWithTheForwardKl) {
  // The change logit 30 below keep (p_change about 1e-13) while both reward critics value a change 20 above keeping:
  // the reverse KL's logit gradient carries p_change and all but vanishes; the forward KL's is alpha (p - q), about
  // -alpha per allowed sample, so gradient descent raises the change logit.
  Learner& L = *learner;
  const int last = L.actor.num_layers() - 1;
  L.actor.bias(last)(3) -= 30.0;
  for (auto* q : {&L.q1, &L.q2}) q->bias(q->num_layers() - 1)(1) += 20.0;
  batch.allowed.setOnes();
  L.compute_actor_grads(batch, noise, lambda);
  auto F = forward_kl_copy(config, L);
  F->compute_actor_grads(batch, noise, lambda);
  const double scale = config.alpha / (1.0 + (config.uses_cost() ? lambda : 0.0));
  const auto bias = L.actor.bias_offset(last) + 3;
  EXPECT_LT(std::abs(L.actor_grad(bias)), 1e-6 * scale) << "reverse KL";
  EXPECT_NEAR(F->actor_grad(bias), -scale, 0.02 * scale) << "forward KL";
}

// The deterministic command k tanh(mu) (without b) of the actor at every column of x, (1 x batch).
nn::RowArray<double> deterministic_accel(const Learner& L, const nn::Matrix<double>& x) {
  nn::Matrix<double> scratch;
  nn::MlpWorkspace<double> ws;
  ws.resize(L.actor.sizes(), static_cast<int>(x.cols()));
  L.actor.forward(actor_input(x, L.heads(), scratch), ws);
  return L.config().accel_scale * ws.output().row(0).array().tanh();
}

TEST_P(GradientCheck, SmoothnessTermIsWTimesTheMeanSquaredCommandChangeAndItsGradientMatches) {
  // The term w mean (a(s) - a(s'))^2 (terminal s' counting 0), checked against the commands computed here, and the
  // whole actor loss against central differences, with the actor seeing a_ego and blind to it.
  for (const bool sees_accel : {true, false}) {
    SCOPED_TRACE(sees_accel ? "actor sees a_ego" : "actor blind to a_ego");
    PasacConfig c = config;
    c.actor_sees_accel = sees_accel;
    c.action_smoothness_weight = 0.3;
    auto S = copy_with(c, *learner);
    c.action_smoothness_weight = 0.0;
    auto plain = copy_with(c, *learner);
    const ActorStats with = S->compute_actor_grads(batch, noise, lambda);
    const ActorStats without = plain->compute_actor_grads(batch, noise, lambda);
    const nn::RowArray<double> a = deterministic_accel(*S, batch.state), a_next = deterministic_accel(*S, batch.next_state);
    double sum = 0.0;
    int live = 0;
    for (int i = 0; i < batch.size(); ++i) {
      if (batch.terminated(i) > 0.5) continue;
      ++live;
      sum += (a(i) - a_next(i)) * (a(i) - a_next(i));
    }
    ASSERT_GT(live, 0);
    ASSERT_LT(live, batch.size()) << "the batch has no terminal transition";
    EXPECT_NEAR(with.smoothness_loss, 0.3 * sum / batch.size(), 1e-12);
    EXPECT_GT(with.smoothness_loss, 1e-6) << "a vacuous check: the commands at s and s' agree";
    EXPECT_NEAR(with.actor_loss, without.actor_loss + with.smoothness_loss, 1e-12);
    EXPECT_EQ(without.smoothness_loss, 0.0);
    const nn::Vector<double> ga = S->actor_grad;
    EXPECT_GT((ga - plain->actor_grad).norm(), 1e-6) << "the term adds no gradient";
    auto loss = [&] { return S->compute_actor_grads(batch, noise, lambda).actor_loss; };
    const int last = S->actor.num_layers() - 1;
    for (int l = 0; l < last; ++l) {
      const auto w = S->actor.weight_offset(l), end = S->actor.bias_offset(l) + S->actor.sizes()[l + 1];
      expect_gradient_matches(S->actor.params(), ga, w, end, loss, "actor hidden layer " + std::to_string(l));
    }
    const auto mean_bias = S->actor.bias_offset(last);
    expect_gradient_matches(S->actor.params(), ga, mean_bias, mean_bias + 1, loss, "mean head bias");
    // Only the mean head's output carries the term: the other heads' biases get the plain gradient.
    for (int row = 1; row < 4; ++row) EXPECT_EQ(ga(mean_bias + row), plain->actor_grad(mean_bias + row)) << "head row " << row;
  }
}

TEST_P(GradientCheck, SmoothnessTermVanishesWhenEverySPrimeIsSOrTerminal) {
  PasacConfig c = config;
  c.action_smoothness_weight = 5.0;
  auto S = copy_with(c, *learner);
  c.action_smoothness_weight = 0.0;
  auto plain = copy_with(c, *learner);
  Batch<double> same = batch;
  same.next_state = same.state;
  EXPECT_EQ(S->compute_actor_grads(same, noise, lambda).smoothness_loss, 0.0);
  plain->compute_actor_grads(same, noise, lambda);
  EXPECT_LT((S->actor_grad - plain->actor_grad).norm(), 1e-12);
  Batch<double> terminal = batch;
  terminal.terminated.setOnes();
  EXPECT_EQ(S->compute_actor_grads(terminal, noise, lambda).smoothness_loss, 0.0);
  plain->compute_actor_grads(terminal, noise, lambda);
  EXPECT_LT((S->actor_grad - plain->actor_grad).norm(), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Variants, GradientCheck,
                         ::testing::Values(Case{Algorithm::kPasacPidLag, true}, Case{Algorithm::kPasacPidLag, false},
                                           Case{Algorithm::kPasac, true},
                                           Case{Algorithm::kPasacPidLag, true, PhaseInput::kCountdown}),
                         [](const ::testing::TestParamInfo<Case>& param_info) {
                           return algorithm_name(param_info.param.algorithm) +
                                  (param_info.param.critic_action_scaled ? "_scaled_action" : "_raw_action") +
                                  (param_info.param.phase_input == PhaseInput::kNone
                                       ? std::string()
                                       : "_phase_" + phase_input_name(param_info.param.phase_input));
                         });

}  // namespace
}  // namespace lc::agent
