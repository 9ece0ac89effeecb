// Probing an exported policy on the states of an evaluation trace (`agent probe`): what its actor does on each
// recorded state of an episode, or on one recorded state with state entries swept over grids. Pure logic on a
// loaded Policy and a trace file; no bridge.
#pragma once

#include <array>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "env_types.hpp"
#include "driving/eval_shields.hpp"
#include "policy.hpp"

namespace lc::app {

// One observation of a trace (a row of agent eval's traces/<label>_d<density>.csv) and what was sent from it.
struct TraceObservation {
  int episode = 0;                          // episode index of the trace
  int step = 0;                             // episode step of the observation (0: the reset)
  std::array<double, kStateDim> state{};    // raw state, StateIndex order
  bool lane_change_allowed = false;         // the bridge's flag: the action sent from here is a decision
  double traced_accel_mps2 = std::numeric_limits<double>::quiet_NaN();  // acceleration sent from here (NaN: last row)
  int traced_lane_change = -1;              // lane change sent from here (-1: last row)
};

// Every episode of a trace file, by episode index, each in step order.
using TraceEpisodes = std::map<int, std::vector<TraceObservation>>;
// Reads a trace file; throws std::runtime_error naming the file and the problem (unreadable, a missing column, a bad
// number, an episode's steps out of order, no rows).
TraceEpisodes read_trace(const std::string& path);
// The observations of one episode of a trace file, in step order (as read_trace; also throws when it is missing).
std::vector<TraceObservation> read_trace_episode(const std::string& path, int episode);

// One state entry swept over an even grid.
struct StateSweep {
  int index = 0;               // StateIndex of the entry
  std::vector<double> values;  // the grid, from FROM to TO inclusive
};

// An even grid from "FROM:TO:COUNT" (COUNT from 2 to 100000); throws std::invalid_argument starting with what.
std::vector<double> parse_grid(const std::string& range, const std::string& what);

// Parses "NAME=FROM:TO:COUNT" (e.g. d_F0=5:80:16); throws std::invalid_argument naming the problem.
StateSweep parse_state_sweep(const std::string& text);

// Sets one state entry from "NAME=VALUE" (e.g. a_ego=0); throws std::invalid_argument naming the problem.
void apply_state_override(std::array<double, kStateDim>& state, const std::string& text);

// What the policy does on one probed state.
struct ProbeRow {
  int episode = 0;                        // episode index of the trace
  int step = 0;                           // episode step of the state
  std::array<double, kStateDim> state{};  // the state the actor was given
  int steps_to_decision = 0;              // the phase of the step (0: a decision step)
  bool lane_change_allowed = false;       // as the policy saw it: the bridge's flag and the lane-change shield
  agent::ActorReading reading;            // the actor's deterministic action, spread and lane-change probability
  double accel_sent_mps2 = 0.0;           // the acceleration after the longitudinal shield (what eval sends)
  double traced_accel_mps2 = std::numeric_limits<double>::quiet_NaN();  // what the trace sent (NaN: not traced)
  int traced_lane_change = -1;            // what the trace sent (-1: not traced)
};

// The policy with shields on every observation of an episode but its last (nothing was sent from it), as eval acts.
std::vector<ProbeRow> probe_episode(agent::Policy& policy, const PolicyShields& shields,
                                    const std::vector<TraceObservation>& episode);

// The policy with shields on one observation with the swept entries set to every combination of their grid values, the first
// sweep outermost (traced values left out). Throws std::invalid_argument when two sweeps set the same entry.
std::vector<ProbeRow> probe_sweeps(agent::Policy& policy, const PolicyShields& shields, const TraceObservation& at,
                                   const std::vector<StateSweep>& sweeps);

// A cut of the longitudinal shield counted as large, m/s^2 (the actor's acceleration minus the one sent).
inline constexpr double kLargeCutMps2 = 1.0;

// How a replay compares with its trace, over rows with a traced action.
struct ReplayAgreement {
  int rows = 0;                      // rows with a traced action
  double max_accel_diff_mps2 = 0.0;  // largest |accel_sent - traced|, m/s^2
  int lane_change_matches = 0;       // rows where the probe's lane change equals the traced one
  int large_cuts = 0;                // rows where the shield cut the actor's acceleration by more than kLargeCutMps2
};
ReplayAgreement replay_agreement(const std::vector<ProbeRow>& rows);

// The probe CSV header (no newline) and one row (no newline); numbers written exactly.
std::string probe_csv_header();
std::string probe_csv_row(const ProbeRow& row);

}  // namespace lc::app
