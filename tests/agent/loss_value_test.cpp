// The learner's targets and losses against a per-sample recomputation written from docs/design_choices.md, Agent.
#include <gtest/gtest.h>

#include <cmath>

#include "batch_fixture.hpp"

namespace lc::agent {
namespace {

using Learner = PasacLearner<double>;

// Hybrid policy quantities of one sample, computed directly from the formulas.
struct SamplePolicy {
  double accel, feature, logp_c, p[2], logp[2];
};

SamplePolicy policy_of(const Learner& L, const nn::Matrix<double>& states, int j, double eps, bool allowed) {
  nn::MlpWorkspace<double> ws;
  ws.resize(L.actor.sizes(), 1);
  L.actor.forward(states.col(j), ws);
  const auto& c = L.config();
  const double mu = ws.output()(0, 0);
  const double log_std = std::min(std::max(ws.output()(1, 0), c.log_std_min), c.log_std_max);
  const double sigma = std::exp(log_std);
  const double u = mu + sigma * eps;
  const double t = std::tanh(u);
  SamplePolicy s{};
  s.accel = c.accel_bias + c.accel_scale * t;
  s.feature = c.critic_action_scaled ? t : s.accel;
  // Density of a_c by change of variables: N(u; mu, sigma) / |da/du|, da/du = k (1 - tanh^2 u).
  const double x = std::atanh(t);
  s.logp_c = -0.5 * std::pow((x - mu) / sigma, 2) - std::log(sigma) - 0.5 * std::log(2 * M_PI) -
             std::log(c.accel_scale * (1 - t * t));
  if (allowed) {
    const double z0 = ws.output()(2, 0), z1 = ws.output()(3, 0);
    s.p[0] = std::exp(z0) / (std::exp(z0) + std::exp(z1));
    s.p[1] = 1 - s.p[0];
    s.logp[0] = std::log(s.p[0]);
    s.logp[1] = std::log(s.p[1]);
  } else {
    s.p[0] = 1;
    s.p[1] = 0;
    s.logp[0] = 0;
    s.logp[1] = 0;  // multiplied by p = 0
  }
  return s;
}

// Q values of one critic at (state column j, feature).
Eigen::Vector2d q_of(const nn::Mlp<double>& net, const nn::Matrix<double>& states, int j, double feature) {
  nn::Vector<double> x(states.rows() + 1);
  x.head(states.rows()) = states.col(j);
  x(states.rows()) = feature;
  nn::MlpWorkspace<double> ws;
  ws.resize(net.sizes(), 1);
  net.forward(x, ws);
  return ws.output().col(0);
}

class LossValues : public ::testing::Test {
 protected:
  void SetUp() override {
    config = test::small_config(Algorithm::kPasacPidLag, true);
    config.log_std_min = -20;
    config.log_std_max = 2;
    Rng init(2);
    learner = std::make_unique<Learner>(config, init);
    Rng data(9);
    batch = test::random_batch<double>(config.state_dim, config.batch_size, data);
    noise = test::noise_row<double>(config.batch_size, data);
    next_noise = test::noise_row<double>(config.batch_size, data);
  }
  PasacConfig config;
  std::unique_ptr<Learner> learner;
  Batch<double> batch;
  nn::RowArray<double> noise, next_noise;
};

TEST_F(LossValues, CriticTargetsAndLossesFollowTheSpec) {
  Learner& L = *learner;
  const CriticStats stats = L.compute_critic_grads(batch, next_noise);
  double sum1 = 0, sum2 = 0, sumc = 0;
  for (int j = 0; j < batch.size(); ++j) {
    const SamplePolicy pn = policy_of(L, batch.next_state, j, next_noise(j), batch.next_allowed(j) > 0.5);
    const auto t1 = q_of(L.q1_target, batch.next_state, j, pn.feature);
    const auto t2 = q_of(L.q2_target, batch.next_state, j, pn.feature);
    const auto tc = q_of(L.qc_target, batch.next_state, j, pn.feature);
    double v = -config.alpha * pn.logp_c, vc = 0;
    for (int d = 0; d < 2; ++d) {
      v += pn.p[d] * (std::min(t1(d), t2(d)) - config.alpha * pn.logp[d]);
      vc += pn.p[d] * tc(d);
    }
    const double not_done = 1 - batch.terminated(j);
    const double y = batch.reward(j) + config.gamma * not_done * v;
    const double yc = batch.cost(j) + config.gamma * not_done * vc;
    EXPECT_NEAR(L.critic_target()(j), y, 1e-10) << "sample " << j;
    EXPECT_NEAR(L.cost_target()(j), yc, 1e-10) << "sample " << j;
    if (batch.terminated(j) > 0.5) {
      EXPECT_EQ(L.critic_target()(j), batch.reward(j));
      EXPECT_EQ(L.cost_target()(j), batch.cost(j));
    }
    const double feature = (batch.accel(j) - config.accel_bias) / config.accel_scale;
    const int a = batch.lane_change(j);
    sum1 += std::pow(q_of(L.q1, batch.state, j, feature)(a) - y, 2);
    sum2 += std::pow(q_of(L.q2, batch.state, j, feature)(a) - y, 2);
    sumc += std::pow(q_of(L.qc, batch.state, j, feature)(a) - yc, 2);
  }
  EXPECT_NEAR(stats.qf1_loss, sum1 / batch.size(), 1e-10);
  EXPECT_NEAR(stats.qf2_loss, sum2 / batch.size(), 1e-10);
  EXPECT_NEAR(stats.qc_loss, sumc / batch.size(), 1e-10);
}

TEST_F(LossValues, ActorLossFollowsTheSpec) {
  Learner& L = *learner;
  const double lambda = 0.35;
  const ActorStats stats = L.compute_actor_grads(batch, noise, lambda);
  double lr = 0, lc = 0;
  for (int j = 0; j < batch.size(); ++j) {
    const SamplePolicy p = policy_of(L, batch.state, j, noise(j), batch.allowed(j) > 0.5);
    const auto q1 = q_of(L.q1, batch.state, j, p.feature);
    const auto q2 = q_of(L.q2, batch.state, j, p.feature);
    const auto qc = q_of(L.qc, batch.state, j, p.feature);
    lr += config.alpha * p.logp_c;
    for (int d = 0; d < 2; ++d) {
      lr += p.p[d] * (config.alpha * p.logp[d] - std::min(q1(d), q2(d)));
      lc += p.p[d] * qc(d);
    }
  }
  lr /= batch.size();
  lc /= batch.size();
  EXPECT_NEAR(stats.loss_r, lr, 1e-10);
  EXPECT_NEAR(stats.loss_c, lc, 1e-10);
  EXPECT_NEAR(stats.actor_loss, (lr + lambda * lc) / (1 + lambda), 1e-10);
}

TEST_F(LossValues, TruncatedTransitionsBootstrapTerminatedDoNot) {
  Learner& L = *learner;
  batch.terminated.setZero();
  L.compute_critic_grads(batch, next_noise);
  const nn::RowArray<double> bootstrapped = L.critic_target();
  batch.terminated.setOnes();
  L.compute_critic_grads(batch, next_noise);
  for (int j = 0; j < batch.size(); ++j) {
    EXPECT_EQ(L.critic_target()(j), batch.reward(j));
    EXPECT_GT(std::abs(bootstrapped(j) - batch.reward(j)), 1e-6) << "sample " << j;
  }
}

TEST_F(LossValues, MaskForcesKeepInTargets) {
  Learner& L = *learner;
  batch.next_allowed.setZero();
  L.compute_critic_grads(batch, next_noise);
  for (int j = 0; j < batch.size(); ++j) {
    EXPECT_EQ(L.next_policy().p0(j), 1.0);
    EXPECT_EQ(L.next_policy().p1(j), 0.0);
  }
  batch.next_allowed.setOnes();
  L.compute_critic_grads(batch, next_noise);
  for (int j = 0; j < batch.size(); ++j) EXPECT_LT(L.next_policy().p0(j), 1.0);
}

}  // namespace
}  // namespace lc::agent
