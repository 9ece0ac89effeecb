// `agent probe`: loads a policy and an evaluation trace, probes the policy (policy_probe.hpp) and writes the table.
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

}  // namespace lc::app
