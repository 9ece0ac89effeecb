// `agent train`: PASAC / PASAC-PIDLag against one or more bridges, writing a run folder.
#pragma once

#include <string>
#include <vector>

#include "run/run_files.hpp"
#include "run/train_config.hpp"

namespace lc::app {

// Where to train and where to write.
struct TrainOptions {
  std::vector<BridgeAddress> bridges;  // one environment per bridge, stepped in turn
  std::string run_dir;                 // runs/<name>: config.toml, progress.csv, episodes.csv, train.log, checkpoints/
  bool resume = false;                 // continue from run_dir/checkpoints/latest.ckpt
};

// Run-folder file names.
inline constexpr const char* kLatestCheckpoint = "checkpoints/latest.ckpt";  // newest checkpoint
inline constexpr const char* kPolicyFile = "policy.lcp";                    // exported actor at the end

// Trains; returns 0 when total_steps are done, 130 when interrupted (SIGINT/SIGTERM; a checkpoint is
// saved first), 1 on a failure (message logged; a checkpoint of what was learned is saved when possible).
int train(const TrainConfig& config, const TrainOptions& options);

}  // namespace lc::app
