// `agent eval`: deterministic policies and SUMO's own driver over fixed evaluation seeds at several
// densities; writes eval.csv, eval.md, eval_episodes.csv and per-step traces.
#pragma once

#include <string>
#include <vector>

#include "run/run_files.hpp"
#include "run/train_config.hpp"

namespace lc::app {

// One controller to evaluate.
struct EvalController {
  std::string label;        // column value in eval.csv, e.g. "pasac_pidlag"
  std::string policy_path;  // exported policy file; empty for SUMO's own driver
};

// What to evaluate and where.
struct EvalOptions {
  std::vector<BridgeAddress> bridges;        // episodes are shared out over the bridges (one thread each)
  std::vector<EvalController> controllers;   // in table order
  std::string out_dir;                       // eval.csv, eval.md, eval_episodes.csv, traces/
};

// The columns of eval.csv, in order.
extern const std::vector<std::string> kEvalColumns;

// Runs the evaluation (config.eval: episodes, densities, seed_base, trace_episodes, trace_collisions; config.env: density
// unit and time limit). Returns 0, 130 when interrupted, 1 on a failure (message printed).
int evaluate(const TrainConfig& config, const EvalOptions& options);

}  // namespace lc::app
