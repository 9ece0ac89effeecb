// The lane-change environment's data: state layout, actions, reset parameters and step results.
// Shared by traci_bridge (which produces them) and every client (agent, rollout). Plain data, no I/O.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace lc {

// Protocol version spoken on the bridge socket (see PROTOCOL.md).
inline constexpr int kProtocolVersion = 1;

// Number of state variables (paper eq. for s).
inline constexpr int kStateDim = 10;

// State indices, in the paper's order: s = {v_F1, d_F1, v_R1, d_R1, v_F0, d_F0, v_R0, d_R0, v_ego, a_ego}.
// F = front, R = rear; 1 = the other (target) lane, 0 = the ego's lane. Speeds m/s, gaps m, accel m/s^2.
enum StateIndex : int {
  kVF1 = 0, kDF1, kVR1, kDR1, kVF0, kDF0, kVR0, kDR0, kVEgo, kAEgo
};

// Names of the state variables, in StateIndex order (used on the wire and in CSV headers).
inline constexpr std::array<const char*, kStateDim> kStateNames = {
    "v_F1", "d_F1", "v_R1", "d_R1", "v_F0", "d_F0", "v_R0", "d_R0", "v_ego", "a_ego"};

// Physical limits and timing of the scenario (docs/design_choices.md, Scenario and Environment).
inline constexpr double kStepLengthS = 0.1;        // one env step = one SUMO step, s
inline constexpr int kDecisionPeriodSteps = 10;    // lane change decided every 10th step (1 s)
inline constexpr double kAccelMinMps2 = -9.8;      // lowest commanded acceleration, m/s^2
inline constexpr double kAccelMaxMps2 = 5.0;       // highest commanded acceleration, m/s^2
inline constexpr double kPerceptionRangeM = 200.0; // perception radius around the ego, m
inline constexpr int kMaxLaneChangeMode = 4095;    // highest SUMO lane-change mode (12 bits: six 2-bit fields)

// Discrete lane-change action.
enum LaneChange : int { kKeepLane = 0, kChangeLane = 1 };

// Who drives the ego during an episode.
enum class EgoDriver {
  kAgent,  // the client's actions are applied (SUMO safety checks off: the ego can crash)
  kSumo,   // SUMO's own driver (IDM + lane-change model, safety on); actions are ignored
};

// One action sent with a step request.
struct Action {
  double accel_mps2 = 0.0;          // commanded acceleration, clipped to [kAccelMinMps2, kAccelMaxMps2]
  int lane_change = kKeepLane;      // 0 keep, 1 change to the other lane (used on decision steps only)
};

// Parameters of one episode, sent with a reset request. Same parameters, same episode.
struct ResetParams {
  std::uint64_t seed = 0;               // episode seed: SUMO --seed and vehicle placement derive from it
  double density_veh_per_km = 15.0;     // traffic density, vehicles per km (per lane if density_per_lane)
  bool density_per_lane = true;         // true: density counts per lane; false: both lanes together
  EgoDriver ego_driver = EgoDriver::kAgent;  // who drives the ego
  double time_limit_s = 200.0;          // episode truncated after this much sim time, s
  int ego_lane_change_mode = 0;         // SUMO lane-change mode of an agent-driven ego, in [0, kMaxLaneChangeMode]
                                        // (0: every commanded change executed; 512: unsafe ones refused)
  double accel_lag_alpha = 1.0;         // actuator lag of an agent-driven ego, in (0, 1]: the executed acceleration
                                        // is a_{t-1} + alpha (a_cmd - a_{t-1}); 1: the command itself (no lag)
  double jerk_weight = 0.005;           // r_jerk = -jerk_weight |a_t - a_{t-1}|, per m/s^2, finite and >= 0
                                        // (0.005: the paper)
};

// The five reward terms of the paper (docs/design_choices.md, Environment), per step.
struct RewardTerms {
  double r_lc = 0.0;         // lane-change penalty, on a step where a lane change is decided
  double r_spd = 0.0;        // speed-band reward, when d_F0 >= 25 m
  double r_dis = 0.0;        // distance penalty, when d_F0 or d_R0 <= 25 m
  double r_collision = 0.0;  // -200 on the step the ego collides
  double r_jerk = 0.0;       // -jerk_weight |a_t - a_{t-1}| (jerk_weight 0.005 by default, the paper)
  // Sum of all five terms.
  double total() const { return r_lc + r_spd + r_dis + r_collision + r_jerk; }
};

// What a reset or step returns. After a reset, the reward terms, cost and actions are zero.
struct StepResult {
  std::array<double, kStateDim> state{};  // s in StateIndex order, raw SI units
  double reward = 0.0;                    // sum of all five reward terms (r_collision included)
  RewardTerms terms;                      // each reward term
  double cost = 0.0;                      // 1 if 0 < TTC < 2.7 s to the ego lane's leader or follower
  double ttc_leader_s = std::numeric_limits<double>::infinity();    // inf when not closing / absent
  double ttc_follower_s = std::numeric_limits<double>::infinity();  // inf when not closing / absent
  bool terminated = false;           // ego collided: no bootstrap
  bool truncated = false;            // end of road or time limit: bootstrap
  bool lane_change_allowed = true;   // the NEXT step is a decision step (its lane_change is used)
  // Info.
  bool collided = false;             // ego registered in a collision on this step
  bool lane_change_executed = false; // a lane change was executed on this step
  int lane_change_commanded = 0;     // lane_change as received (0 on non-decision steps it was ignored)
  double accel_commanded_mps2 = 0.0; // acceleration as received (before clipping)
  double accel_executed_mps2 = 0.0;  // ego acceleration SUMO realised on this step (after clipping and lag), m/s^2
  int ego_lane = 0;                  // ego lane index (0 = rightmost)
  double ego_pos_m = 0.0;            // ego front bumper position along the road, m
  double ego_speed_mps = 0.0;        // ego speed, m/s
  double sim_time_s = 0.0;           // SUMO time after the step, s
  int episode_step = 0;              // steps taken in this episode (0 after reset)
};

}  // namespace lc

namespace lc {

// Properties of one bridge's environment that are not compile-time constants (sent in the handshake).
struct EnvSpec {
  std::string sumo_version;        // as SUMO reports it, e.g. "SUMO v1_15_0+dfsg"
  std::string bridge_version;      // traci_bridge's version
  bool sublane = false;            // true: --lateral-resolution 0.8 (SL2015 lane changes take time)
  double road_length_m = 1000.0;   // length of the road, m
  int lanes = 2;                   // number of lanes
  double ttc_threshold_s = 2.7;    // cost is 1 when 0 < TTC < this, s
  double missing_gap_m = 200.0;    // gap reported for an absent vehicle (or one beyond it), m
  double speed_limit_mps = 16.67;  // road speed limit (scale of the speed entries), m/s
  // Protocol constants, sent in the handshake too (defaults are this build's values; a client
  // decoding a spec gets the bridge's values).
  int protocol = kProtocolVersion;                 // bridge protocol version
  double accel_low_mps2 = kAccelMinMps2;           // lowest accepted acceleration, m/s^2
  double accel_high_mps2 = kAccelMaxMps2;          // highest accepted acceleration, m/s^2
  int lane_change_actions = 2;                     // number of discrete lane-change actions
  double step_length_s = kStepLengthS;             // sim time per env step, s
  int decision_period_steps = kDecisionPeriodSteps;  // steps between lane-change decisions
};

// An error the environment reports to its client; `code` is one of PROTOCOL.md's error codes.
struct EnvError : std::runtime_error {
  std::string code;  // e.g. "not_reset", "sumo_error", "bad_request"
  EnvError(std::string error_code, const std::string& message)
      : std::runtime_error(message), code(std::move(error_code)) {}
};

}  // namespace lc
