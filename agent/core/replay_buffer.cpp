#include "replay_buffer.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace lc::agent {

ReplayBuffer::ReplayBuffer(std::int64_t capacity, int state_dim, std::uint64_t seed)
    : capacity_(capacity), state_dim_(state_dim), stride_(2 * static_cast<std::int64_t>(state_dim) + 3), rng_(seed) {
  if (capacity <= 0) throw std::invalid_argument("ReplayBuffer: capacity must be > 0");
  if (state_dim <= 0) throw std::invalid_argument("ReplayBuffer: state_dim must be > 0");
  values_ = std::make_unique_for_overwrite<float[]>(static_cast<std::size_t>(capacity_ * stride_));
  flags_ = std::make_unique_for_overwrite<std::uint8_t[]>(static_cast<std::size_t>(capacity_ * 4));
}

void ReplayBuffer::add(const Transition& t) {
  if (t.state.size() != static_cast<std::size_t>(state_dim_) || t.next_state.size() != static_cast<std::size_t>(state_dim_))
    throw std::invalid_argument("ReplayBuffer::add: state has " + std::to_string(t.state.size()) + " entries, next_state " +
                                std::to_string(t.next_state.size()) + ", expected " + std::to_string(state_dim_));
  for (int i = 0; i < state_dim_; ++i) {
    if (!std::isfinite(t.state[i])) throw std::invalid_argument("ReplayBuffer::add: state[" + std::to_string(i) + "] is not finite");
    if (!std::isfinite(t.next_state[i]))
      throw std::invalid_argument("ReplayBuffer::add: next_state[" + std::to_string(i) + "] is not finite");
  }
  if (!std::isfinite(t.accel_mps2)) throw std::invalid_argument("ReplayBuffer::add: accel_mps2 is not finite");
  if (!std::isfinite(t.reward)) throw std::invalid_argument("ReplayBuffer::add: reward is not finite");
  if (!std::isfinite(t.cost)) throw std::invalid_argument("ReplayBuffer::add: cost is not finite");
  if (t.lane_change != 0 && t.lane_change != 1)
    throw std::invalid_argument("ReplayBuffer::add: lane_change must be 0 or 1, got " + std::to_string(t.lane_change));
  for (const int steps : {t.steps_to_decision, t.next_steps_to_decision})
    if (steps < 0 || steps >= kDecisionPeriodSteps)
      throw std::invalid_argument("ReplayBuffer::add: steps to the next decision step must be in [0, " +
                                  std::to_string(kDecisionPeriodSteps - 1) + "], got " + std::to_string(steps));
  float* row = &values_[static_cast<std::size_t>(next_ * stride_)];
  for (int i = 0; i < state_dim_; ++i) {
    row[i] = static_cast<float>(t.state[i]);
    row[state_dim_ + i] = static_cast<float>(t.next_state[i]);
  }
  row[2 * state_dim_] = static_cast<float>(t.accel_mps2);
  row[2 * state_dim_ + 1] = static_cast<float>(t.reward);
  row[2 * state_dim_ + 2] = static_cast<float>(t.cost);
  std::uint8_t* flag = &flags_[static_cast<std::size_t>(next_ * 4)];
  flag[0] = static_cast<std::uint8_t>(t.lane_change);
  flag[1] = t.terminated ? 1 : 0;
  flag[2] = static_cast<std::uint8_t>((t.lane_change_allowed ? 1 : 0) | t.steps_to_decision << 1);
  flag[3] = static_cast<std::uint8_t>((t.next_lane_change_allowed ? 1 : 0) | t.next_steps_to_decision << 1);
  next_ = (next_ + 1) % capacity_;
  if (size_ < capacity_) ++size_;
  ++total_added_;
}

void ReplayBuffer::sample_indices(int n, std::vector<std::int64_t>& indices) {
  if (size_ == 0) throw std::logic_error("ReplayBuffer::sample_indices: the buffer is empty");
  indices.resize(static_cast<std::size_t>(n));
  for (auto& index : indices) index = static_cast<std::int64_t>(rng_.below(static_cast<std::uint64_t>(size_)));
}

void ReplayBuffer::gather(const std::vector<std::int64_t>& indices, const ObsNormalizer& normalizer,
                          Batch<float>& batch, PhaseInput phase) const {
  const int n = static_cast<int>(indices.size());
  const int rows = state_dim_ + phase_input_width(phase);
  if (batch.size() != n || batch.state.rows() != rows) batch.resize(rows, n);
  if (normalizer.size() != static_cast<std::size_t>(state_dim_))
    throw std::invalid_argument("ReplayBuffer::gather: normalizer has " + std::to_string(normalizer.size()) +
                                " entries, state_dim is " + std::to_string(state_dim_));
  // Random rows of a large buffer miss the cache: ask for all of them first, then read them in order.
  for (const std::int64_t slot : indices) {
    const float* row = &values_[static_cast<std::size_t>(slot * stride_)];
    for (std::int64_t k = 0; k < stride_; k += 16) __builtin_prefetch(row + k);
    __builtin_prefetch(row + stride_ - 1);
    __builtin_prefetch(&flags_[static_cast<std::size_t>(slot * 4)]);
  }
  for (int j = 0; j < n; ++j) {
    const std::int64_t slot = indices[static_cast<std::size_t>(j)];
    const float* row = &values_[static_cast<std::size_t>(slot * stride_)];
    const std::uint8_t* flag = &flags_[static_cast<std::size_t>(slot * 4)];
    normalizer.apply(row, batch.state.col(j).data());
    normalizer.apply(row + state_dim_, batch.next_state.col(j).data());
    batch.accel(j) = row[2 * state_dim_];
    batch.reward(j) = row[2 * state_dim_ + 1];
    batch.cost(j) = row[2 * state_dim_ + 2];
    batch.lane_change(j) = flag[0];
    batch.terminated(j) = flag[1] ? 1.0f : 0.0f;
    batch.allowed(j) = (flag[2] & 1) ? 1.0f : 0.0f;
    batch.next_allowed(j) = (flag[3] & 1) ? 1.0f : 0.0f;
    if (rows > state_dim_) {
      batch.state(state_dim_, j) = static_cast<float>(phase_feature(phase, flag[2] >> 1));
      batch.next_state(state_dim_, j) = static_cast<float>(phase_feature(phase, flag[3] >> 1));
    }
  }
}

std::uint64_t ReplayBuffer::memory_bytes() const {
  return static_cast<std::uint64_t>(capacity_ * stride_) * sizeof(float) + static_cast<std::uint64_t>(capacity_ * 4);
}

void ReplayBuffer::restore(std::int64_t size, std::int64_t next, std::uint64_t total_added, const float* values,
                           const std::uint8_t* flags) {
  if (size < 0 || size > capacity_ || next < 0 || next >= capacity_ || (size < capacity_ && next != size))
    throw std::invalid_argument("ReplayBuffer::restore: inconsistent size " + std::to_string(size) + " / next " +
                                std::to_string(next) + " for capacity " + std::to_string(capacity_));
  for (std::int64_t i = 0; i < size; ++i)
    for (int k = 2; k < 4; ++k)
      if ((flags[i * 4 + k] >> 1) >= kDecisionPeriodSteps)
        throw std::invalid_argument("ReplayBuffer::restore: slot " + std::to_string(i) + " holds a decision phase of " +
                                    std::to_string(flags[i * 4 + k] >> 1) + " steps, outside [0, " +
                                    std::to_string(kDecisionPeriodSteps - 1) + "]");
  std::memcpy(values_.get(), values, static_cast<std::size_t>(size * stride_) * sizeof(float));
  std::memcpy(flags_.get(), flags, static_cast<std::size_t>(size * 4));
  size_ = size;
  next_ = next;
  total_added_ = total_added;
}

}  // namespace lc::agent
