// Adam optimiser with PyTorch's semantics (torch.optim.Adam, no weight decay, no amsgrad).
#pragma once

#include <cmath>
#include <cstdint>
#include <type_traits>

#include "nn/float_kernels.hpp"
#include "nn/mlp.hpp"

namespace lc::agent::nn {

template <class T>
class Adam {
 public:
  Adam() = default;
  // Zero moments for num_params parameters; lr is the step size, betas and eps as in PyTorch.
  Adam(Eigen::Index num_params, double lr, double beta1 = 0.9, double beta2 = 0.999, double eps = 1e-8)
      : lr_(lr), beta1_(beta1), beta2_(beta2), eps_(eps),
        m_(Vector<T>::Zero(num_params)), v_(Vector<T>::Zero(num_params)) {}

  // One step: m = b1 m + (1-b1) g; v = b2 v + (1-b2) g^2; p -= lr/(1-b1^t) * m / (sqrt(v)/sqrt(1-b2^t) + eps).
  void step(Vector<T>& params, const Vector<T>& grads) {
    const Coefficients c = next_coefficients();
    if constexpr (std::is_same_v<T, float>) {
      kernels::adam_step(params.data(), grads.data(), m_.data(), v_.data(), params.size(), c.step_size, c.sqrt_bc2,
                         c.b1, c.one_minus_b1, c.b2, c.one_minus_b2, c.eps);
    } else {
      auto p = params.array();
      auto m = m_.array();
      auto v = v_.array();
      const auto g = grads.array();
      m = c.b1 * m + c.one_minus_b1 * g;
      v = c.b2 * v + c.one_minus_b2 * g.square();
      p -= c.step_size * (m / (v.sqrt() / c.sqrt_bc2 + c.eps));
    }
  }

  // step(), then target = keep target + tau params (Polyak averaging towards the new parameters), in one pass.
  void step_with_polyak(Vector<T>& params, const Vector<T>& grads, Vector<T>& target, T keep, T tau) {
    if constexpr (std::is_same_v<T, float>) {
      const Coefficients c = next_coefficients();
      kernels::adam_step_polyak(params.data(), grads.data(), m_.data(), v_.data(), target.data(), params.size(),
                                c.step_size, c.sqrt_bc2, c.b1, c.one_minus_b1, c.b2, c.one_minus_b2, c.eps, keep, tau);
    } else {
      step(params, grads);
      target = keep * target + tau * params;
    }
  }

  // First moments, (num_params).
  Vector<T>& first_moment() { return m_; }
  const Vector<T>& first_moment() const { return m_; }
  // Second moments, (num_params).
  Vector<T>& second_moment() { return v_; }
  const Vector<T>& second_moment() const { return v_; }
  // Number of steps taken.
  std::uint64_t step_count() const { return step_count_; }
  // Sets the number of steps taken (checkpoint restore).
  void set_step_count(std::uint64_t steps) { step_count_ = steps; }
  // Learning rate.
  double lr() const { return lr_; }

 private:
  // Constants of one step, in T.
  struct Coefficients {
    T step_size, sqrt_bc2, b1, one_minus_b1, b2, one_minus_b2, eps;
  };
  // Counts the step and returns its constants: step_size = lr / (1 - b1^t), sqrt_bc2 = sqrt(1 - b2^t).
  Coefficients next_coefficients() {
    ++step_count_;
    const double bias_correction1 = 1.0 - std::pow(beta1_, static_cast<double>(step_count_));
    const double bias_correction2 = 1.0 - std::pow(beta2_, static_cast<double>(step_count_));
    return {static_cast<T>(lr_ / bias_correction1), static_cast<T>(std::sqrt(bias_correction2)), static_cast<T>(beta1_),
            static_cast<T>(1.0 - beta1_),           static_cast<T>(beta2_),                      static_cast<T>(1.0 - beta2_),
            static_cast<T>(eps_)};
  }

  double lr_ = 1e-3;               // step size
  double beta1_ = 0.9;             // first-moment decay
  double beta2_ = 0.999;           // second-moment decay
  double eps_ = 1e-8;              // denominator offset
  Vector<T> m_;                    // first moments, (num_params)
  Vector<T> v_;                    // second moments, (num_params)
  std::uint64_t step_count_ = 0;   // steps taken
};

}  // namespace lc::agent::nn
