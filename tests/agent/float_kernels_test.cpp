// The single-precision path (vectorised loops of nn/float_kernels, sgemm) against the double-precision
// path (plain loops, dgemm), which the gradient checks verify. Sizes are odd so that vector tails run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "batch_fixture.hpp"
#include "nn/adam.hpp"
#include "nn/float_kernels.hpp"
#include "nn/mlp.hpp"
#include "pasac_learner.hpp"
#include "rng.hpp"

namespace lc::agent {
namespace {

// Largest |a - b| / (1 + |b|) over two equally long vectors.
template <class A, class B>
double max_rel_diff(const A& a, const B& b) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const double x = static_cast<double>(a.data()[i]), y = static_cast<double>(b.data()[i]);
    worst = std::max(worst, std::abs(x - y) / (1.0 + std::abs(y)));
  }
  return worst;
}

TEST(FloatKernels, ReportAnInstructionSet) {
  const std::string isa = nn::kernels::instruction_set();
  EXPECT_TRUE(isa == "avx512" || isa == "avx2" || isa == "baseline") << isa;
}

TEST(FloatKernels, AdamMatchesDoubleOverManySteps) {
  const int n = 1037;
  Rng rng(3);
  nn::Vector<float> pf(n);
  nn::Vector<double> pd(n);
  for (int i = 0; i < n; ++i) pd(i) = pf(i) = static_cast<float>(rng.uniform(-1, 1));
  const nn::Vector<double> start = pd;
  nn::Adam<float> af(n, 3e-3);
  nn::Adam<double> ad(n, 3e-3);
  for (int s = 0; s < 20; ++s) {
    nn::Vector<float> gf(n);
    nn::Vector<double> gd(n);
    for (int i = 0; i < n; ++i) gd(i) = gf(i) = static_cast<float>(rng.uniform(-2, 2) * (i % 7 == 0 ? 1e-6 : 1.0));
    af.step(pf, gf);
    ad.step(pd, gd);
  }
  EXPECT_LT(max_rel_diff(pf, pd), 1e-6);
  EXPECT_LT(max_rel_diff(af.second_moment(), ad.second_moment()), 1e-5);
  EXPECT_GT((pd - start).cwiseAbs().maxCoeff(), 1e-2);  // 20 steps of about lr each
}

TEST(FloatKernels, AdamWithPolyakEqualsAdamThenPolyak) {
  const int n = 517;
  Rng rng(5);
  nn::Vector<float> p1(n), t1(n), g(n);
  for (int i = 0; i < n; ++i) {
    p1(i) = static_cast<float>(rng.uniform(-1, 1));
    t1(i) = static_cast<float>(rng.uniform(-1, 1));
    g(i) = static_cast<float>(rng.uniform(-1, 1));
  }
  nn::Vector<float> p2 = p1, t2 = t1;
  nn::Adam<float> a1(n, 1e-2), a2(n, 1e-2);
  for (int s = 0; s < 3; ++s) {
    a1.step_with_polyak(p1, g, t1, 0.995f, 0.005f);
    a2.step(p2, g);
    t2 = 0.995f * t2 + 0.005f * p2;
  }
  EXPECT_LT(max_rel_diff(p1, p2), 1e-7);
  EXPECT_LT(max_rel_diff(t1, t2), 1e-7);
  EXPECT_GT((t1 - p1).cwiseAbs().maxCoeff(), 0.01f);  // the target lags the parameters
}

// A float and a double network with the same weights.
struct NetPair {
  nn::Mlp<float> f;
  nn::Mlp<double> d;
  explicit NetPair(const std::vector<int>& sizes) : f(sizes), d(sizes) {
    Rng rng(11);
    d.init_pytorch_default(rng);
    f.params() = d.params().cast<float>();
    d.params() = f.params().cast<double>();
  }
};

// Forward, weight backward, input-row backward and its column-subset form agree between float and double
// for an output as narrow as the critics' (2), the actor's (4), and one too wide for the narrow kernel (9).
TEST(FloatKernels, MlpPassesMatchDouble) {
  for (const int out : {2, 4, 9}) {
    SCOPED_TRACE("output width " + std::to_string(out));
    const int in = 11, batch = 23;
    NetPair net({in, 37, 19, out});
    Rng rng(13);
    nn::Matrix<double> xd(in, batch);
    for (Eigen::Index i = 0; i < xd.size(); ++i) xd.data()[i] = rng.uniform(-2, 2);
    const nn::Matrix<float> xf = xd.cast<float>();
    nn::MlpWorkspace<float> wf;
    nn::MlpWorkspace<double> wd;
    wf.resize(net.f.sizes(), batch);
    wd.resize(net.d.sizes(), batch);
    net.f.forward(xf, wf);
    net.d.forward(xd.cast<float>().cast<double>(), wd);
    EXPECT_LT(max_rel_diff(wf.output(), wd.output()), 1e-5);

    nn::Matrix<double> dy(out, batch);
    for (Eigen::Index i = 0; i < dy.size(); ++i) dy.data()[i] = rng.uniform(-1, 1);
    wd.output_grad() = dy;
    wf.output_grad() = dy.cast<float>();
    nn::Vector<float> gf = nn::Vector<float>::Zero(net.f.num_params());
    nn::Vector<double> gd = nn::Vector<double>::Zero(net.d.num_params());
    net.f.backward_params(xf, wf, gf);
    net.d.backward_params(xd.cast<float>().cast<double>(), wd, gd);
    EXPECT_LT(max_rel_diff(gf, gd), 1e-5);
    EXPECT_GT(gd.cwiseAbs().maxCoeff(), 1e-3);

    wd.output_grad() = dy;
    wf.output_grad() = dy.cast<float>();
    nn::RowArray<float> rf(batch);
    nn::RowArray<double> rd(batch);
    net.f.backward_input_row(wf, in - 1, rf);
    net.d.backward_input_row(wd, in - 1, rd);
    EXPECT_LT(max_rel_diff(rf, rd), 1e-5);

    // Every third sample, gradients packed: equals the full pass restricted to those samples.
    std::vector<int> cols;
    for (int j = 0; j < batch; j += 3) cols.push_back(j);
    const int m = static_cast<int>(cols.size());
    nn::Matrix<float> packed(out, m);
    for (int k = 0; k < m; ++k) packed.col(k) = dy.col(cols[k]).cast<float>();
    nn::MlpWorkspace<float> scratch;
    scratch.resize(net.f.sizes(), batch);
    nn::RowArray<float> sub = nn::RowArray<float>::Zero(batch);
    net.f.backward_input_row_columns(wf, cols.data(), m, packed.data(), scratch, in - 1, sub);
    for (int j = 0; j < batch; ++j) {
      const bool picked = j % 3 == 0;
      EXPECT_NEAR(sub(j), picked ? rd(j) : 0.0, 1e-5 * (1.0 + std::abs(rd(j)))) << "sample " << j;
    }
  }
}

// The fused critic step (each critic's Adam step and target average right after its gradient) leaves the
// learner exactly where the separate calls do, and the float learner follows the double one.
TEST(FloatKernels, FusedCriticStepEqualsSeparateCallsAndFollowsDouble) {
  PasacConfig config = test::small_config(Algorithm::kPasacPidLag, true);
  config.critic_hidden = {37, 19};
  config.actor_hidden = {33, 17};
  config.batch_size = 29;
  config.tau = 0.05;
  Rng init_a(1), init_b(1), init_d(1);
  PasacLearner<float> fused(config, init_a), separate(config, init_b);
  PasacLearner<double> reference(config, init_d);
  Rng data(2);
  const Batch<double> bd = test::random_batch<double>(config.state_dim, config.batch_size, data);
  Batch<float> bf;
  bf.resize(config.state_dim, config.batch_size);
  bf.state = bd.state.cast<float>();
  bf.next_state = bd.next_state.cast<float>();
  bf.accel = bd.accel.cast<float>();
  bf.lane_change = bd.lane_change;
  bf.reward = bd.reward.cast<float>();
  bf.cost = bd.cost.cast<float>();
  bf.terminated = bd.terminated.cast<float>();
  bf.allowed = bd.allowed.cast<float>();
  bf.next_allowed = bd.next_allowed.cast<float>();
  const nn::RowArray<double> noise_d = test::noise_row<double>(config.batch_size, data);
  const nn::RowArray<float> noise_f = noise_d.cast<float>();
  reference.actor.params() = fused.actor.params().cast<double>();
  for (auto [d, f] : {std::pair{&reference.q1, &fused.q1}, {&reference.q2, &fused.q2}, {&reference.qc, &fused.qc}})
    d->params() = f->params().cast<double>();
  reference.q1_target = reference.q1;
  reference.q2_target = reference.q2;
  reference.qc_target = reference.qc;

  for (int s = 0; s < 3; ++s) {
    const CriticStats a = fused.critic_step(bf, noise_f);
    const CriticStats b = separate.compute_critic_grads(bf, noise_f);
    separate.step_critics();
    separate.update_targets();
    const CriticStats r = reference.compute_critic_grads(bd, noise_d);
    reference.step_critics();
    reference.update_targets();
    EXPECT_EQ(a.qf1_loss, b.qf1_loss);
    EXPECT_EQ(a.qc_loss, b.qc_loss);
    EXPECT_NEAR(a.qf1_loss, r.qf1_loss, 1e-4 * (1.0 + r.qf1_loss));
    EXPECT_NEAR(a.qc_loss, r.qc_loss, 1e-4 * (1.0 + r.qc_loss));
  }
  EXPECT_LT(max_rel_diff(fused.q1.params(), separate.q1.params()), 1e-7);
  EXPECT_LT(max_rel_diff(fused.qc_target.params(), separate.qc_target.params()), 1e-7);
  EXPECT_LT(max_rel_diff(fused.q2.params(), reference.q2.params()), 1e-5);
  EXPECT_LT(max_rel_diff(fused.q2_target.params(), reference.q2_target.params()), 1e-5);
  EXPECT_GT((reference.q2_target.params() - reference.q2.params()).cwiseAbs().maxCoeff(), 1e-4);

  const ActorStats af = fused.compute_actor_grads(bf, noise_f, 0.3);
  const ActorStats ar = reference.compute_actor_grads(bd, noise_d, 0.3);
  EXPECT_NEAR(af.actor_loss, ar.actor_loss, 1e-4 * (1.0 + std::abs(ar.actor_loss)));
  EXPECT_LT(max_rel_diff(fused.actor_grad, reference.actor_grad), 1e-4);
  EXPECT_GT(reference.actor_grad.cwiseAbs().maxCoeff(), 1e-4);
}

}  // namespace
}  // namespace lc::agent
