#include "policy.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "binary_io.hpp"

namespace lc::agent {

namespace {

constexpr char kPolicyMagic[9] = "LCPOLICY";

// Checks raw_state, writes the actor's input (scaled state, phase input, a_ego hidden if the actor is blind to it)
// and runs the actor on it: ws.output() holds its one output column.
void run_actor(const nn::Mlp<float>& actor, nn::MlpWorkspace<float>& ws, nn::Matrix<float>& input,
               const ObsNormalizer& normalizer, const HeadConstants& heads, std::span<const double> raw_state,
               int steps_to_decision) {
  const auto dim = normalizer.size();
  if (static_cast<std::size_t>(actor.in_size()) != dim + static_cast<std::size_t>(phase_input_width(heads.phase_input)))
    throw std::invalid_argument("act: the actor has " + std::to_string(actor.in_size()) + " inputs, expected " +
                                std::to_string(dim) + " state entries and the phase input " +
                                phase_input_name(heads.phase_input));
  if (raw_state.size() != dim)
    throw std::invalid_argument("act: state has " + std::to_string(raw_state.size()) + " entries, expected " + std::to_string(dim));
  for (std::size_t i = 0; i < dim; ++i)
    if (!std::isfinite(raw_state[i])) throw std::invalid_argument("act: state[" + std::to_string(i) + "] is not finite");
  if (ws.batch != 1) ws.resize(actor.sizes(), 1);
  if (input.rows() != actor.in_size() || input.cols() != 1) input.resize(actor.in_size(), 1);
  normalizer.apply(raw_state.data(), input.data());
  const double phase = phase_feature(heads.phase_input, steps_to_decision);  // checks the range in every mode
  if (heads.phase_input != PhaseInput::kNone) input(static_cast<Eigen::Index>(dim), 0) = static_cast<float>(phase);
  if (!heads.actor_sees_accel && input.rows() > kAccelStateRow) input(kAccelStateRow, 0) = 0.0F;
  actor.forward(input, ws);
}

}  // namespace

HybridAction act_with_actor(const nn::Mlp<float>& actor, nn::MlpWorkspace<float>& ws, nn::Matrix<float>& input,
                            const ObsNormalizer& normalizer, const HeadConstants& heads,
                            std::span<const double> raw_state, bool lane_change_allowed, bool deterministic, Rng& rng,
                            int steps_to_decision) {
  run_actor(actor, ws, input, normalizer, heads, raw_state, steps_to_decision);
  return act_from_output<float>(ws.output().col(0), lane_change_allowed, deterministic, heads, rng);
}

void put_version2_fields(BinaryWriter& w, const ShieldSettings& shield, bool actor_sees_accel) {
  w.put(static_cast<std::uint8_t>(shield.enabled));
  w.put(shield.min_gap_m);
  w.put(shield.min_ttc_s);
  w.put(static_cast<std::uint8_t>(actor_sees_accel));
}

void get_version2_fields(BinaryReader& r, ShieldSettings& shield, bool& actor_sees_accel) {
  shield.enabled = r.get<std::uint8_t>("lane_change_shield") != 0;
  shield.min_gap_m = r.get<double>("shield_min_gap_m");
  shield.min_ttc_s = r.get<double>("shield_min_ttc_s");
  actor_sees_accel = r.get<std::uint8_t>("actor_sees_accel") != 0;
}

void put_version3_fields(BinaryWriter& w, int ego_lane_change_mode) {
  w.put(static_cast<std::int32_t>(ego_lane_change_mode));
}

void get_version3_fields(BinaryReader& r, int& ego_lane_change_mode) {
  ego_lane_change_mode = r.get<std::int32_t>("ego_lane_change_mode");
}

void put_phase_input(BinaryWriter& w, PhaseInput phase) { w.put(static_cast<std::uint32_t>(phase)); }

PhaseInput get_phase_input(BinaryReader& r) {
  const auto code = r.get<std::uint32_t>("phase_input");
  if (code > static_cast<std::uint32_t>(PhaseInput::kCountdown))
    throw CheckpointError("unknown phase_input code " + std::to_string(code));
  return static_cast<PhaseInput>(code);
}

void put_version5_fields(BinaryWriter& w, const LongitudinalShieldSettings& shield, double accel_lag_alpha) {
  w.put(static_cast<std::uint8_t>(shield.enabled));
  w.put(shield.min_gap_m);
  w.put(shield.brake_mps2);
  w.put(accel_lag_alpha);
}

void get_version5_fields(BinaryReader& r, LongitudinalShieldSettings& shield, double& accel_lag_alpha) {
  shield.enabled = r.get<std::uint8_t>("longitudinal_shield") != 0;
  shield.min_gap_m = r.get<double>("longitudinal_shield_gap_m");
  shield.brake_mps2 = r.get<double>("longitudinal_shield_brake_mps2");
  accel_lag_alpha = r.get<double>("accel_lag_alpha");
}

Policy::Policy(nn::Mlp<float> actor, ObsNormalizer normalizer, HeadConstants heads, DrivingSettings driving)
    : actor_(std::move(actor)), normalizer_(std::move(normalizer)), heads_(heads), driving_(driving) {
  if (normalizer_.size() + static_cast<std::size_t>(phase_input_width(heads_.phase_input)) !=
      static_cast<std::size_t>(actor_.in_size()))
    throw std::invalid_argument("Policy: normalizer size and phase input " + phase_input_name(heads_.phase_input) +
                                " do not match the actor input");
  if (actor_.out_size() != 4) throw std::invalid_argument("Policy: actor must have 4 outputs");
  driving_.validate();
  ws_.resize(actor_.sizes(), 1);
  input_.resize(actor_.in_size(), 1);
}

HybridAction Policy::act(std::span<const double> raw_state, bool lane_change_allowed, bool deterministic, Rng& rng,
                         int steps_to_decision) {
  return act_with_actor(actor_, ws_, input_, normalizer_, heads_, raw_state, lane_change_allowed, deterministic, rng,
                        steps_to_decision);
}

ActorReading Policy::read(std::span<const double> raw_state, bool lane_change_allowed, int steps_to_decision) {
  run_actor(actor_, ws_, input_, normalizer_, heads_, raw_state, steps_to_decision);
  const auto out = ws_.output().col(0);
  Rng unused_rng(0);  // deterministic acting draws nothing
  ActorReading reading;
  reading.deterministic = act_from_output<float>(out, lane_change_allowed, true, heads_, unused_rng);
  reading.accel_log_std = std::clamp(static_cast<double>(out(1)), heads_.log_std_min, heads_.log_std_max);
  reading.p_change = change_probability(static_cast<double>(out(2)), static_cast<double>(out(3)));
  return reading;
}

void Policy::set_actor_params(const nn::Vector<float>& params) {
  if (params.size() != actor_.num_params())
    throw std::invalid_argument("Policy::set_actor_params: " + std::to_string(params.size()) + " parameters, expected " +
                                std::to_string(actor_.num_params()));
  actor_.params() = params;
}

void Policy::save(const std::string& path) const {
  BinaryWriter w;
  const auto& sizes = actor_.sizes();
  w.put(static_cast<std::uint32_t>(sizes.size()));
  for (int s : sizes) w.put(static_cast<std::int32_t>(s));
  w.put(static_cast<std::uint64_t>(actor_.num_params()));
  w.put_array(actor_.params().data(), static_cast<std::size_t>(actor_.num_params()));
  w.put(heads_.log_std_min);
  w.put(heads_.log_std_max);
  w.put(heads_.accel_scale);
  w.put(heads_.accel_bias);
  w.put(static_cast<std::uint8_t>(heads_.logprob_includes_scale));
  w.put(static_cast<std::uint32_t>(normalizer_.size()));
  w.put_array(normalizer_.low().data(), normalizer_.size());
  w.put_array(normalizer_.high().data(), normalizer_.size());
  w.put(static_cast<std::uint8_t>(normalizer_.enabled()));
  put_version2_fields(w, driving_.lane_change_shield, heads_.actor_sees_accel);
  put_version3_fields(w, driving_.ego_lane_change_mode);
  put_phase_input(w, heads_.phase_input);
  put_version5_fields(w, driving_.longitudinal_shield, driving_.accel_lag_alpha);
  write_container_atomic(path, kPolicyMagic, kFileVersion, w.bytes());
}

Policy Policy::load(const std::string& path) {
  std::uint32_t version = 0;
  const std::string payload = read_container(path, kPolicyMagic, 1, kFileVersion, version);
  BinaryReader r(payload);
  const auto layers = r.get<std::uint32_t>("actor layer count");
  if (layers < 2 || layers > 64) throw CheckpointError(path + ": implausible actor layer count " + std::to_string(layers));
  std::vector<int> sizes(layers);
  for (auto& s : sizes) s = r.get<std::int32_t>("actor layer size");
  nn::Mlp<float> actor;
  try {
    actor = nn::Mlp<float>(sizes);
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(path + ": bad actor shape: " + e.what());
  }
  const auto count = r.get<std::uint64_t>("actor parameter count");
  if (count != static_cast<std::uint64_t>(actor.num_params()))
    throw CheckpointError(path + ": actor parameter count " + std::to_string(count) + " does not match its shape (" +
                          std::to_string(actor.num_params()) + ")");
  r.get_array(actor.params().data(), count, "actor parameters");
  HeadConstants heads;
  heads.log_std_min = r.get<double>("log_std_min");
  heads.log_std_max = r.get<double>("log_std_max");
  heads.accel_scale = r.get<double>("accel_scale");
  heads.accel_bias = r.get<double>("accel_bias");
  heads.logprob_includes_scale = r.get<std::uint8_t>("logprob_includes_scale") != 0;
  const auto dim = r.get<std::uint32_t>("normalizer size");
  if (dim != static_cast<std::uint32_t>(sizes.front()) && dim + 1 != static_cast<std::uint32_t>(sizes.front()))
    throw CheckpointError(path + ": normalizer size " + std::to_string(dim) + " does not match the actor input " +
                          std::to_string(sizes.front()));
  std::vector<double> low(dim), high(dim);
  r.get_array(low.data(), dim, "state_low");
  r.get_array(high.data(), dim, "state_high");
  const bool enabled = r.get<std::uint8_t>("normalizer enabled") != 0;
  DrivingSettings driving;
  if (version >= 2) get_version2_fields(r, driving.lane_change_shield, heads.actor_sees_accel);
  if (version >= 3) get_version3_fields(r, driving.ego_lane_change_mode);
  if (version >= 4) {
    try {
      heads.phase_input = get_phase_input(r);
    } catch (const CheckpointError& e) {
      throw CheckpointError(path + ": " + e.what());
    }
  }
  if (version >= 5) get_version5_fields(r, driving.longitudinal_shield, driving.accel_lag_alpha);
  if (r.remaining() != 0) throw CheckpointError(path + ": " + std::to_string(r.remaining()) + " unread payload bytes");
  try {
    return Policy(std::move(actor), ObsNormalizer(low, high, enabled), heads, driving);
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(path + ": " + e.what());
  }
}

}  // namespace lc::agent
