// What a learner's critics value on one state, for given accelerations: the twin reward critics (their minimum,
// as the targets and the actor use them) and the cost critic, per lane-change choice. For probing a trained
// checkpoint; inputs are assembled exactly as the gradient step assembles them.
#pragma once

#include <span>
#include <vector>

#include "pasac_agent.hpp"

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

}  // namespace lc::agent
