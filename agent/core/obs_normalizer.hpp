// Fixed observation scaling: x_norm = (x - mid) / half_range with mid, half_range from the env spec's
// state_low / state_high, so in-range states map to [-1, 1] (values beyond the bounds map beyond +-1).
// Disabled, it is the identity. Pure: no state besides the bounds.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace lc::agent {

class ObsNormalizer {
 public:
  ObsNormalizer() = default;
  // Bounds per state entry (same length); enabled = false makes it the identity. Throws on bad bounds.
  ObsNormalizer(std::vector<double> low, std::vector<double> high, bool enabled)
      : low_(std::move(low)), high_(std::move(high)), enabled_(enabled) {
    if (low_.size() != high_.size()) throw std::invalid_argument("ObsNormalizer: state_low and state_high differ in length");
    offset_.resize(low_.size());
    inv_half_range_.resize(low_.size());
    for (std::size_t i = 0; i < low_.size(); ++i) {
      if (!std::isfinite(low_[i]) || !std::isfinite(high_[i]) || !(high_[i] > low_[i]))
        throw std::invalid_argument("ObsNormalizer: state bound " + std::to_string(i) + " needs finite low < high (got " +
                                    std::to_string(low_[i]) + ", " + std::to_string(high_[i]) + ")");
      offset_[i] = 0.5 * (low_[i] + high_[i]);
      inv_half_range_[i] = 2.0 / (high_[i] - low_[i]);
    }
  }

  // Number of state entries.
  std::size_t size() const { return low_.size(); }
  // Scaled value of entry i.
  double apply(std::size_t i, double x) const { return enabled_ ? (x - offset_[i]) * inv_half_range_[i] : x; }
  // Scales n = size() raw values into out (any arithmetic type).
  template <class In, class Out>
  void apply(const In* raw, Out* out) const {
    for (std::size_t i = 0; i < low_.size(); ++i) out[i] = static_cast<Out>(apply(i, static_cast<double>(raw[i])));
  }
  // Lower bounds (raw units).
  const std::vector<double>& low() const { return low_; }
  // Upper bounds (raw units).
  const std::vector<double>& high() const { return high_; }
  // Whether scaling is applied.
  bool enabled() const { return enabled_; }

 private:
  std::vector<double> low_;             // state_low, raw units
  std::vector<double> high_;            // state_high, raw units
  std::vector<double> offset_;          // (low + high) / 2
  std::vector<double> inv_half_range_;  // 2 / (high - low)
  bool enabled_ = false;                // false: identity
};

}  // namespace lc::agent
