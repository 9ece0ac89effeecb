// A stand-alone acting policy: the actor network, the observation scaling and the head constants.
// Used for evaluation (loaded from an exported policy file) and for acting in one thread while another
// thread trains (PasacAgent::copy_policy_to refreshes it: one memcpy of the actor parameters).
#pragma once

#include <span>
#include <string>

#include "binary_io.hpp"
#include "driving_settings.hpp"
#include "hybrid_policy.hpp"
#include "nn/mlp.hpp"
#include "obs_normalizer.hpp"
#include "pasac_config.hpp"
#include "rng.hpp"

namespace lc::agent {

// Acts with an actor: scales raw_state, appends the phase input of steps_to_decision (heads.phase_input), runs
// the actor on one column, applies the heads.
HybridAction act_with_actor(const nn::Mlp<float>& actor, nn::MlpWorkspace<float>& ws, nn::Matrix<float>& input,
                            const ObsNormalizer& normalizer, const HeadConstants& heads,
                            std::span<const double> raw_state, bool lane_change_allowed, bool deterministic, Rng& rng,
                            int steps_to_decision);

// What the actor says about one state besides the action it takes (for probing a trained policy).
struct ActorReading {
  HybridAction deterministic;  // the action Policy::act takes with deterministic = true
  double accel_log_std = 0.0;  // clamped log-std of the Gaussian u behind a_c (spread of the sampled acceleration)
  double p_change = 0.0;       // softmax probability of a lane change before the mask (what it would do if allowed)
};

// The fields that version 2 of policy and checkpoint files adds, in file order: the lane-change shield
// (enabled u8, min_gap_m, min_ttc_s f64) and actor_sees_accel (u8).
void put_version2_fields(BinaryWriter& w, const ShieldSettings& shield, bool actor_sees_accel);
// Reads the fields put_version2_fields writes (no range checks: DrivingSettings::validate does them).
void get_version2_fields(BinaryReader& r, ShieldSettings& shield, bool& actor_sees_accel);
// The field that version 3 of policy and checkpoint files adds: the ego's SUMO lane-change mode (i32).
void put_version3_fields(BinaryWriter& w, int ego_lane_change_mode);
// Reads the field put_version3_fields writes (no range check: DrivingSettings::validate does it).
void get_version3_fields(BinaryReader& r, int& ego_lane_change_mode);
// The field that version 4 of policy files adds, also in checkpoints: the phase input (u32).
void put_phase_input(BinaryWriter& w, PhaseInput phase);
// Reads the field put_phase_input writes; throws CheckpointError on an unknown code.
PhaseInput get_phase_input(BinaryReader& r);

// The fields that version 5 of policy and checkpoint files adds, in file order: the longitudinal shield (enabled u8,
// min_gap_m, brake_mps2 f64) and the actuator lag (accel_lag_alpha f64).
void put_version5_fields(BinaryWriter& w, const LongitudinalShieldSettings& shield, double accel_lag_alpha);
// Reads the fields put_version5_fields writes (no range checks: DrivingSettings::validate does them).
void get_version5_fields(BinaryReader& r, LongitudinalShieldSettings& shield, double& accel_lag_alpha);

class Policy {
 public:
  // Version of the exported policy file format (2 adds the lane-change shield, 3 the ego's lane-change mode,
  // 4 the phase input, 5 the longitudinal shield and the actuator lag; 1 to 4 still load, with the shields
  // off / mode 0 / no phase input / no lag).
  static constexpr std::uint32_t kFileVersion = 5;

  Policy() = default;
  // A policy from an actor, its observation scaling, head constants and driving settings.
  Policy(nn::Mlp<float> actor, ObsNormalizer normalizer, HeadConstants heads, DrivingSettings driving = {});

  // Reads an exported policy file; throws CheckpointError saying why a file is refused.
  static Policy load(const std::string& path);
  // Writes the policy file atomically (magic "LCPOLICY", see README).
  void save(const std::string& path) const;

  // Action for a raw state: deterministic a_c = b + k tanh(mu), a_d = argmax (masked); else sampled with rng.
  // steps_to_decision: env steps to the next decision step (0 on one), the phase input if the policy has one.
  // Throws std::invalid_argument on a wrong state length, a non-finite state value or a phase out of range.
  HybridAction act(std::span<const double> raw_state, bool lane_change_allowed, bool deterministic, Rng& rng,
                   int steps_to_decision = 0);

  // The deterministic action and the heads' spread and lane-change probability for a raw state (same checks as act).
  ActorReading read(std::span<const double> raw_state, bool lane_change_allowed, int steps_to_decision = 0);

  // Actor network.
  const nn::Mlp<float>& actor() const { return actor_; }
  // Replaces the actor parameters (same shape; no allocation). Throws on a shape mismatch.
  void set_actor_params(const nn::Vector<float>& params);
  // Lane-change shield the policy was trained with (the caller applies it to lane_change_allowed).
  const ShieldSettings& shield() const { return driving_.lane_change_shield; }
  // SUMO lane-change mode of the ego the policy was trained with (the caller sends it with every reset).
  int ego_lane_change_mode() const { return driving_.ego_lane_change_mode; }
  // Everything the policy drives with besides its actor (shields, lane-change mode, actuator lag).
  const DrivingSettings& driving() const { return driving_; }
  // Observation scaling.
  const ObsNormalizer& normalizer() const { return normalizer_; }
  // Head constants.
  const HeadConstants& heads() const { return heads_; }

 private:
  nn::Mlp<float> actor_;               // s -> {mean, log-std, 2 logits}
  ObsNormalizer normalizer_;           // raw -> scaled state
  HeadConstants heads_;                // clamp and squash constants
  DrivingSettings driving_;            // shields, lane-change mode and actuator lag of training
  nn::MlpWorkspace<float> ws_;         // one-column activations
  nn::Matrix<float> input_;            // scaled state and phase input, (input_dim x 1)
};

}  // namespace lc::agent
