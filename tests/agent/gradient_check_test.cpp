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
