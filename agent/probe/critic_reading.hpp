// What a learner's critics value on one state, for given accelerations: the twin reward critics (their minimum,
// as the targets and the actor use them) and the cost critic, per lane-change choice. For probing a trained
// checkpoint; inputs are assembled exactly as the gradient step assembles them.
#pragma once

#include <span>
#include <vector>

#include "pasac_agent.hpp"
#include "policy.hpp"

namespace lc::agent {

// The critics at (s, a_c) for both lane-change choices.
struct CriticReading {
  double accel_mps2 = 0.0;  // a_c, m/s^2
  double q_keep = 0.0;      // min(Q1, Q2) with a_d = keep
  double q_change = 0.0;    // min(Q1, Q2) with a_d = change
  double qc_keep = 0.0;     // Qc with a_d = keep (0 for PASAC, which has no cost critic)
  double qc_change = 0.0;   // Qc with a_d = change (0 for PASAC)
};

// The critics of agent on raw_state (state_dim raw values) with the phase input of steps_to_decision, one reading
// per acceleration. Throws std::invalid_argument on a wrong state length, a non-finite value or an acceleration
// outside [b - k, b + k].
std::vector<CriticReading> read_critics(const PasacAgent& agent, std::span<const double> raw_state,
                                        int steps_to_decision, const std::vector<double>& accels_mps2);

// The lane-change choice on one state: the actor's, and the soft-greedy target of its critics that both
// lane-change losses (agent.lane_change_head_loss) have as their minimum.
struct LaneChoiceReading {
  double accel_mps2 = 0.0;       // the actor's deterministic a_c, m/s^2; the critics are read there
  double p_change = 0.0;         // the actor's lane-change probability (before any mask)
  double v_keep = 0.0;           // min(Q1, Q2) - lambda Qc of keeping (PASAC: min(Q1, Q2))
  double v_change = 0.0;         // the same of changing
  double target_p_change = 0.0;  // softmax(v / alpha) of changing, alpha the checkpoint's
};

// The lane-change choice of agent's critics and of actor (the agent's own, Policy from make_policy()) on raw_state
// with the phase input of steps_to_decision, with the agent's lambda. Throws std::invalid_argument as read_critics.
LaneChoiceReading read_lane_choice(const PasacAgent& agent, Policy& actor, std::span<const double> raw_state,
                                   int steps_to_decision);

}  // namespace lc::agent
