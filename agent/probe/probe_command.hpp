// `agent probe` and `agent critics`: load a policy (or a checkpoint) and an evaluation trace, probe it
// (policy_probe.hpp, critic_reading.hpp) and write the table.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace lc::app {

// What to probe and where the table goes.
struct ProbeOptions {
  std::string policy_path;                 // exported policy file (.lcp)
  std::string trace_path;                  // trace of agent eval (OUT/traces/<label>_d<density>.csv)
  std::optional<int> episode;              // episode of the trace (0 when not given)
  bool all_episodes = false;               // replay every episode (not with episode or sweeps)
  std::optional<int> step;                 // step whose state is swept (needed with sweeps, only with them)
  std::vector<std::string> sweeps;         // NAME=FROM:TO:COUNT, one per swept entry
  std::vector<std::string> overrides;      // NAME=VALUE, set in every probed state
  std::string config_path;                 // the evaluation's TOML config (its [eval] shield keys); empty: defaults
  std::vector<std::string> sets;           // the evaluation's overrides
  std::string out_path;                    // CSV to write; empty: standard output
};

// Runs the probe and writes its table; a replay also prints its agreement with the trace on standard error.
// Returns 0; throws std::exception naming the problem (bad option, unreadable file, bad trace row).
int probe(const ProbeOptions& options);

// What `agent critics` reads: a checkpoint's critics on one recorded state, over a grid of accelerations; or, with
// decisions, the lane-change choice of its actor and of its critics on every decision step.
struct CriticProbeOptions {
  std::string checkpoint_path;             // training checkpoint (latest.ckpt or step_N.ckpt)
  std::string trace_path;                  // trace of agent eval
  std::optional<int> episode;              // episode of the trace (0 when not given)
  std::optional<int> step;                 // step of the episode whose state is read (needed without decisions)
  bool decisions = false;                  // one row per decision step where a lane change is allowed
  bool all_episodes = false;               // with decisions: every episode of the trace (not with episode)
  std::string accel_grid = "-9.8:5:75";    // FROM:TO:COUNT, m/s^2, within [b - k, b + k]
  std::vector<std::string> overrides;      // NAME=VALUE, set in the state
  std::string out_path;                    // CSV to write; empty: standard output
};

// Writes one row per acceleration: min(Q1, Q2) and Qc for keeping and changing lane, with the checkpoint's lambda
// and its actor's own deterministic acceleration on that state. With decisions: one row per decision step (the
// actor's acceleration and lane-change probability, the critics' v = min(Q1, Q2) - lambda Qc of each choice there and
// their soft-greedy probability of changing), and on standard error how often the two choices differ. Returns 0;
// throws std::exception naming the problem.
int probe_critics(const CriticProbeOptions& options);

}  // namespace lc::app
