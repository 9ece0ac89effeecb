// `agent watch`: drives one bridge (usually over sumo-gui) with a training run's newest policy,
// deterministically, episode after episode until SIGINT/SIGTERM. Between episodes it looks for a newer
// policy file or checkpoint of the run and reloads it. It only reads the run folder.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "policy.hpp"
#include "run/run_files.hpp"

namespace lc::app {

// What to watch and how.
struct WatchOptions {
  BridgeAddress bridge;              // the bridge to drive
  std::string run_dir;               // the training run's folder (runs/<name>)
  double density_veh_per_km = 15.0;  // traffic density of every episode, veh/km
  std::uint64_t seed = 1;            // seed of the first episode (then one more per episode)
  double time_limit_s = 0.0;         // episode time limit, s (0: the run's env.time_limit_s)
  double poll_s = 1.0;               // wait between looks while the run has no policy yet, s
};

// One file of a run that holds a policy: policy.lcp, checkpoints/step_N.ckpt or checkpoints/latest.ckpt.
struct PolicySource {
  std::filesystem::path path;                // the file
  std::filesystem::file_time_type mtime{};   // its modification time
  bool checkpoint = false;                   // a checkpoint (else an exported policy file)
};

// The run's newest policy source by modification time (on a tie: policy.lcp, then step_N.ckpt, then
// latest.ckpt, the cheapest to read); nullopt when the run holds none yet. Skips .tmp files (half-written).
std::optional<PolicySource> newest_policy_source(const std::filesystem::path& run_dir);

// Reads a policy source: Policy::load for a policy file, the checkpoint's actor for a checkpoint. Throws
// agent::CheckpointError saying why a file is refused. env_steps is set to the checkpoint's step (-1 for a policy file).
agent::Policy load_policy_source(const PolicySource& source, std::int64_t& env_steps);

// Runs the watch loop. Returns 130 once interrupted, 1 on a failure (message printed).
int watch(const WatchOptions& options);

}  // namespace lc::app
