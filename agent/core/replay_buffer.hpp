// Replay buffer: fixed capacity ring of transitions in single precision, uniform sampling with its own
// seeded RNG. Stores raw states; scaling happens when a batch is gathered.
// Memory: capacity * ((2 state_dim + 3) * 4 + 4) bytes, i.e. 96 MB for 1e6 transitions of a 10-dim state.
// The decision phase of s and s' (steps to the next decision step) shares the mask bytes: bit 0 is the mask,
// bits 1-4 the steps.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "obs_normalizer.hpp"
#include "pasac_learner.hpp"
#include "rng.hpp"

namespace lc::agent {

// One environment transition (s, a, r, c, s').
struct Transition {
  std::span<const double> state;       // s, raw units (state_dim)
  double accel_mps2 = 0.0;             // a_c taken, m/s^2
  int lane_change = 0;                 // a_d taken (0 keep, 1 change; keep where not allowed)
  double reward = 0.0;                 // r
  double cost = 0.0;                   // c
  std::span<const double> next_state;  // s', raw units (state_dim)
  bool terminated = false;             // s' terminal (collision): no bootstrap
  bool lane_change_allowed = true;     // mask at s
  bool next_lane_change_allowed = true;  // mask at s'
  int steps_to_decision = 0;           // env steps from s to the next decision step, [0, kDecisionPeriodSteps - 1]
  int next_steps_to_decision = 0;      // the same for s'
};

class ReplayBuffer {
 public:
  // Empty buffer for capacity transitions of state_dim entries; sampling seeded by seed.
  ReplayBuffer(std::int64_t capacity, int state_dim, std::uint64_t seed);

  // Appends a transition, overwriting the oldest when full. Throws std::invalid_argument on a wrong
  // state length, a non-finite value, lane_change outside {0, 1} or a phase outside [0, kDecisionPeriodSteps - 1].
  void add(const Transition& t);
  // Draws n indices uniformly (with replacement) from the stored transitions; throws if empty.
  void sample_indices(int n, std::vector<std::int64_t>& indices);
  // Copies the transitions at indices into batch (resized if needed), scaling states with normalizer; with a
  // phase input, each state's column ends with its phase_feature().
  void gather(const std::vector<std::int64_t>& indices, const ObsNormalizer& normalizer, Batch<float>& batch,
              PhaseInput phase = PhaseInput::kNone) const;

  // Stored transitions.
  std::int64_t size() const { return size_; }
  // Maximum number of transitions.
  std::int64_t capacity() const { return capacity_; }
  // Slot the next add() writes.
  std::int64_t next_index() const { return next_; }
  // Transitions added in total.
  std::uint64_t total_added() const { return total_added_; }
  // State width.
  int state_dim() const { return state_dim_; }
  // Bytes of the storage at full capacity (reserved up front; pages become resident as it fills).
  std::uint64_t memory_bytes() const;
  // Raw state of slot i (state_dim floats).
  const float* state_at(std::int64_t i) const { return values_.get() + i * stride_; }
  // Stored a_c of slot i, m/s^2.
  float accel_at(std::int64_t i) const { return values_[static_cast<std::size_t>(i * stride_ + 2 * state_dim_)]; }
  // Stored reward of slot i.
  float reward_at(std::int64_t i) const { return values_[static_cast<std::size_t>(i * stride_ + 2 * state_dim_ + 1)]; }
  // Sampling RNG (for checkpoints).
  Rng& rng() { return rng_; }
  const Rng& rng() const { return rng_; }

  // Raw storage (for checkpoints), slots [0, size()) valid: (capacity x (2 state_dim + 3)) floats.
  const float* values() const { return values_.get(); }
  // Flag bytes, slots [0, size()) valid: (capacity x 4): a_d, terminated, then mask | steps << 1 at s and at s'.
  const std::uint8_t* flags() const { return flags_.get(); }
  // Floats per slot: s, s', a_c, r, c.
  std::int64_t stride() const { return stride_; }
  // Restores the first `size` slots and the ring position (checkpoint load); throws on inconsistent sizes or
  // a stored phase outside [0, kDecisionPeriodSteps - 1].
  void restore(std::int64_t size, std::int64_t next, std::uint64_t total_added, const float* values,
               const std::uint8_t* flags);

 private:
  std::int64_t capacity_;         // slots
  int state_dim_;                 // state width
  std::int64_t stride_;           // floats per slot: s, s', a_c, r, c
  std::unique_ptr<float[]> values_;         // (capacity x stride) floats, uninitialised until written
  std::unique_ptr<std::uint8_t[]> flags_;   // (capacity x 4): a_d, terminated, allowed | steps << 1 at s and s'
  std::int64_t size_ = 0;         // filled slots
  std::int64_t next_ = 0;         // slot of the next add
  std::uint64_t total_added_ = 0; // adds so far
  Rng rng_;                       // sampling RNG
};

}  // namespace lc::agent
