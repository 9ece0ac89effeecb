// The agent program: `agent train`, `agent eval`, `agent watch`, `agent export`, `agent probe`, `agent critics`, `agent print-config`.
#include <CLI/CLI.hpp>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <spdlog/spdlog.h>

#include "blas_kernel.hpp"
#include "evaluator.hpp"
#include "pasac_agent.hpp"
#include "probe_command.hpp"
#include "trainer.hpp"
#include "watcher.hpp"

extern "C" void openblas_set_num_threads(int num_threads);  // from OpenBLAS (Eigen's BLAS backend)

namespace {

namespace fs = std::filesystem;
using namespace lc::app;

// The value of option `name` in argv ("--name VALUE" or "--name=VALUE"), or "" when absent.
std::string option_value(int argc, char** argv, const std::string& name) {
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == name && i + 1 < argc) return argv[i + 1];
    if (arg.rfind(name + "=", 0) == 0) return arg.substr(name.size() + 1);
  }
  return "";
}

std::vector<BridgeAddress> parse_bridges(const std::vector<std::string>& texts) {
  std::vector<BridgeAddress> out;
  for (const auto& t : texts) out.push_back(parse_bridge_address(t));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  // Faster GEMM kernels than OpenBLAS's own pick (blas_kernel.hpp), before any output; probed for the long
  // runs of `train` (and for `kernels`, which says what train would run).
  // A resumed run keeps the kernels it trained with (agent train --resume DIR; agent kernels --run DIR says which).
  const std::string command = argc > 1 ? argv[1] : "";
  const std::string run_dir = command == "train"     ? option_value(argc, argv, "--resume")
                              : command == "kernels" ? option_value(argc, argv, "--run")
                                                     : "";
  if (!run_dir.empty()) lc::platform::keep_run_blas_core(run_dir);
  lc::platform::reexec_with_preferred_blas_core(argv, command == "train" || command == "kernels");
  CLI::App app{"agent: PASAC / PASAC-PIDLag for safe lane changes, over traci_bridge"};
  app.require_subcommand(1);

  // --- train ---
  auto* train_cmd = app.add_subcommand("train", "train against one or more bridges, writing runs/<name>/");
  std::string config_path;           // TOML config (configs/pasac_pidlag.toml); empty: built-in defaults
  std::vector<std::string> sets;     // section.key=value overrides
  std::vector<std::string> bridges{"127.0.0.1:9100"};  // bridge addresses
  std::string runs_dir = "runs";     // parent of run folders
  std::string run_name;              // run folder name (default <algorithm>_s<seed>)
  std::string resume_dir;            // run folder to continue
  std::string algorithm;             // shortcut for --set agent.algorithm=...
  long long seed = -1;               // shortcut for --set train.seed=...
  long long total_steps = -1;        // shortcut for --set train.total_steps=...
  train_cmd->add_option("--config", config_path, "TOML config file (keys: configs/README.md)");
  train_cmd->add_option("--set", sets, "override a key, e.g. --set pid.pid_form=incremental (repeatable)");
  train_cmd->add_option("--bridge", bridges, "bridge host:port (repeatable; default 127.0.0.1:9100)");
  train_cmd->add_option("--runs-dir", runs_dir, "where run folders go (default runs)");
  train_cmd->add_option("--run-name", run_name, "run folder name (default <algorithm>_s<seed>)");
  train_cmd->add_option("--resume", resume_dir, "continue the run in this folder from its latest checkpoint");
  train_cmd->add_option("--algorithm", algorithm, "pasac, pasac_pidlag, pasac_lag or pasac_penalty");
  train_cmd->add_option("--seed", seed, "run seed");
  train_cmd->add_option("--total-steps", total_steps, "environment steps");

  // --- eval ---
  auto* eval_cmd = app.add_subcommand("eval", "evaluate policies and SUMO's own driver; writes eval.csv and eval.md");
  std::vector<std::string> policies;  // LABEL=policy file
  bool sumo_driver = false;           // add SUMO's own driver as controller "sumo"
  std::string out_dir = "results";    // output folder
  std::vector<std::string> eval_bridges{"127.0.0.1:9100"};
  std::string eval_config_path;
  std::vector<std::string> eval_sets;
  long long episodes = -1;
  std::vector<double> densities;
  eval_cmd->add_option("--policy", policies, "LABEL=PATH of an exported policy, e.g. pasac_pidlag=results/policies/pasac_pidlag.lcp (repeatable)");
  eval_cmd->add_flag("--sumo-driver", sumo_driver, "also evaluate SUMO's own driver (controller 'sumo')");
  eval_cmd->add_option("--bridge", eval_bridges, "bridge host:port (repeatable; episodes are shared out)");
  eval_cmd->add_option("--out", out_dir, "output folder (default results)");
  eval_cmd->add_option("--config", eval_config_path,
                       "TOML config ([eval], [env] and, for eval.longitudinal_shield = on, [shield] keys are used)");
  eval_cmd->add_option("--set", eval_sets, "override a key, e.g. --set eval.trace_episodes=5");
  eval_cmd->add_option("--episodes", episodes, "episodes per density and controller (default 400)");
  eval_cmd->add_option("--densities", densities, "densities, veh/km (default 10 15 18)")->delimiter(',');

  // --- watch ---
  auto* watch_cmd = app.add_subcommand(
      "watch", "drive a bridge (e.g. over sumo-gui) with a run's newest policy, reloading it whenever the run saves one");
  WatchOptions watch_options;
  std::string watch_bridge = "127.0.0.1:9100";
  watch_cmd->add_option("--run", watch_options.run_dir, "training run folder (runs/<name>; only read)")->required();
  watch_cmd->add_option("--bridge", watch_bridge, "bridge host:port (default 127.0.0.1:9100)");
  watch_cmd->add_option("--density", watch_options.density_veh_per_km, "traffic density, veh/km (default 15)")
      ->check(CLI::Range(0.0, 1000.0));
  watch_cmd->add_option("--seed", watch_options.seed, "seed of the first episode, one more per episode (default 1)");
  watch_cmd->add_option("--time-limit-s", watch_options.time_limit_s,
                        "episode time limit, s (default: the run's env.time_limit_s)")
      ->check(CLI::NonNegativeNumber);

  // --- export ---
  auto* export_cmd = app.add_subcommand("export", "write the actor of a checkpoint as a policy file");
  std::string checkpoint_path, policy_out;
  export_cmd->add_option("--checkpoint", checkpoint_path, "checkpoint file")->required();
  export_cmd->add_option("--out", policy_out, "policy file to write")->required();

  // --- probe ---
  auto* probe_cmd = app.add_subcommand(
      "probe", "what a policy does on the states of an eval trace, or on one of them with entries swept over grids");
  ProbeOptions probe_options;
  int probe_episode = 0, probe_step = 0;
  probe_cmd->add_option("--policy", probe_options.policy_path, "exported policy file (.lcp)")->required();
  probe_cmd->add_option("--trace", probe_options.trace_path, "trace of agent eval (OUT/traces/<label>_d<density>.csv)")
      ->required();
  auto* probe_episode_opt = probe_cmd->add_option("--episode", probe_episode, "episode of the trace (default 0)");
  probe_cmd->add_flag("--all-episodes", probe_options.all_episodes, "replay every episode of the trace (not with --sweep)");
  auto* probe_step_opt = probe_cmd->add_option("--step", probe_step, "with --sweep: the step of the episode whose state is swept");
  probe_cmd->add_option("--sweep", probe_options.sweeps,
                        "NAME=FROM:TO:COUNT: a state entry over an even grid, e.g. d_F0=5:80:76 (repeatable: every "
                        "combination, the first sweep outermost)");
  probe_cmd->add_option("--state", probe_options.overrides, "NAME=VALUE: set a state entry in every probed state (repeatable)");
  probe_cmd->add_option("--out", probe_options.out_path, "CSV to write (default: standard output)");
  probe_cmd->add_option("--config", probe_options.config_path, "the evaluation's TOML config (its [eval] shield keys are used)");
  probe_cmd->add_option("--set", probe_options.sets, "the evaluation's overrides, e.g. --set eval.longitudinal_shield=on");

  // --- critics ---
  auto* critics_cmd = app.add_subcommand(
      "critics", "what a checkpoint's critics value on one state of an eval trace, over a grid of accelerations; "
                 "with --decisions, the lane-change choice of its actor and of its critics on every decision step");
  CriticProbeOptions critics_options;
  int critics_episode = 0, critics_step = 0;
  critics_cmd->add_option("--checkpoint", critics_options.checkpoint_path, "training checkpoint (checkpoints/*.ckpt)")
      ->required();
  critics_cmd->add_option("--trace", critics_options.trace_path, "trace of agent eval (OUT/traces/<label>_d<density>.csv)")
      ->required();
  auto* critics_episode_opt = critics_cmd->add_option("--episode", critics_episode, "episode of the trace (default 0)");
  auto* critics_step_opt =
      critics_cmd->add_option("--step", critics_step, "step of the episode whose state is read (not with --decisions)");
  critics_cmd->add_flag("--decisions", critics_options.decisions,
                        "one row per decision step where a lane change is allowed: the actor's acceleration and "
                        "lane-change probability, the critics' v = min(Q1, Q2) - lambda Qc of keeping and changing "
                        "there, and their soft-greedy probability of changing softmax(v / alpha)");
  critics_cmd->add_flag("--all-episodes", critics_options.all_episodes, "with --decisions: every episode of the trace");
  critics_cmd->add_option("--accel-grid", critics_options.accel_grid,
                          "FROM:TO:COUNT accelerations, m/s^2 (default -9.8:5:75)");
  critics_cmd->add_option("--state", critics_options.overrides, "NAME=VALUE: set a state entry (repeatable)");
  critics_cmd->add_option("--out", critics_options.out_path, "CSV to write (default: standard output)");

  // --- print-config ---
  auto* print_cmd = app.add_subcommand("print-config",
                                       "print the default config, or with --config/--set the config a run would use (every key documented)");
  std::string print_algorithm = "pasac_pidlag";
  std::string print_config_path;           // a config file to resolve (default: none, the defaults)
  std::vector<std::string> print_sets;     // overrides applied after it, as `agent train --set`
  bool print_aliases = false;              // print the old names of moved keys instead
  auto* print_algorithm_opt = print_cmd->add_option("--algorithm", print_algorithm, "pasac, pasac_pidlag, pasac_lag or pasac_penalty");
  print_cmd->add_option("--config", print_config_path, "TOML config file to resolve, as `agent train --config`");
  print_cmd->add_option("--set", print_sets, "override a key, as `agent train --set` (repeatable)");
  print_cmd->add_flag("--aliases", print_aliases,
                      "print the keys that moved to another table instead, as TOML: [aliases] \"old.key\" = \"new.key\"");

  // --- kernels ---
  auto* kernels_cmd = app.add_subcommand("kernels", "print which OpenBLAS kernels run, why, and how they were checked");
  std::string kernels_run_dir;  // used before parsing, by keep_run_blas_core() at the top of main(); declared for --help
  kernels_cmd->add_option("--run", kernels_run_dir, "a run folder: the kernels `agent train --resume` of it would run");

  CLI11_PARSE(app, argc, argv);

  // One BLAS thread unless OPENBLAS_NUM_THREADS says otherwise: OpenBLAS's idle threads spin, and the
  // trainer already overlaps environment steps (one thread) with gradient steps (another).
  if (std::getenv("OPENBLAS_NUM_THREADS") == nullptr) openblas_set_num_threads(1);

  try {
    if (*kernels_cmd) {
      std::cout << lc::platform::blas_core_description() << "\n";
      return 0;
    }
    if (*print_cmd) {
      if (print_aliases) {
        std::cout << "# Keys that moved to another table: a config file or --set may give the old name, which reads as "
                     "the new one; print-config writes the new one.\n[aliases]\n";
        for (const auto& [old_key, new_key] : key_aliases()) std::cout << '"' << old_key << "\" = \"" << new_key << "\"\n";
        return 0;
      }
      if (print_config_path.empty() && print_sets.empty()) {
        std::cout << to_toml(default_config(print_algorithm));
        return 0;
      }
      if (print_algorithm_opt->count() > 0) print_sets.insert(print_sets.begin(), "agent.algorithm=" + print_algorithm);
      std::cout << to_toml(load_config(print_config_path, print_sets));
      return 0;
    }
    if (*export_cmd) {
      auto agent = lc::agent::PasacAgent::load_checkpoint(checkpoint_path);
      agent->export_policy(policy_out);
      std::cout << "exported " << checkpoint_path << " -> " << policy_out << "\n";
      return 0;
    }
    if (*critics_cmd) {
      if (critics_episode_opt->count() > 0) critics_options.episode = critics_episode;
      if (critics_step_opt->count() > 0) critics_options.step = critics_step;
      return probe_critics(critics_options);
    }
    if (*probe_cmd) {
      if (probe_episode_opt->count() > 0) probe_options.episode = probe_episode;
      if (probe_step_opt->count() > 0) probe_options.step = probe_step;
      return probe(probe_options);
    }
    if (*watch_cmd) {
      watch_options.bridge = parse_bridge_address(watch_bridge);
      return watch(watch_options);
    }
    if (*train_cmd) {
      TrainOptions options;
      options.bridges = parse_bridges(bridges);
      if (!resume_dir.empty()) {
        if (!fs::is_directory(resume_dir))
          throw std::invalid_argument("--resume " + resume_dir + ": no such run folder (give runs/<name> of an earlier run)");
        if (!fs::exists(fs::path(resume_dir) / kLatestCheckpoint))
          throw std::invalid_argument("--resume " + resume_dir + ": it holds no " + kLatestCheckpoint +
                                      " (the run saved no checkpoint yet: start it again without --resume)");
        options.resume = true;
        options.run_dir = resume_dir;
        if (config_path.empty()) config_path = (fs::path(resume_dir) / "config.toml").string();
      }
      if (!algorithm.empty()) sets.insert(sets.begin(), "agent.algorithm=" + algorithm);
      if (seed >= 0) sets.push_back("train.seed=" + std::to_string(seed));
      if (total_steps >= 0) sets.push_back("train.total_steps=" + std::to_string(total_steps));
      TrainConfig config = load_config(config_path, sets);
      if (options.run_dir.empty()) {
        if (run_name.empty())
          run_name = lc::agent::algorithm_name(config.agent.algorithm) + "_s" + std::to_string(config.train.seed);
        options.run_dir = (fs::path(runs_dir) / run_name).string();
        if (fs::exists(fs::path(options.run_dir) / kLatestCheckpoint))
          throw std::invalid_argument("run folder " + options.run_dir +
                                      " already holds a run: use --resume " + options.run_dir + " or another --run-name");
      }
      return train(config, options);
    }
    if (*eval_cmd) {
      if (episodes > 0) eval_sets.push_back("eval.episodes=" + std::to_string(episodes));
      TrainConfig config = load_config(eval_config_path, eval_sets);
      if (!densities.empty()) config.eval.densities = densities;
      validate(config);
      EvalOptions options;
      options.bridges = parse_bridges(eval_bridges);
      options.out_dir = out_dir;
      for (const auto& p : policies) {
        const auto eq = p.find('=');
        if (eq == std::string::npos || eq == 0 || eq + 1 == p.size())
          throw std::invalid_argument("--policy '" + p + "': expected LABEL=PATH");
        options.controllers.push_back({p.substr(0, eq), p.substr(eq + 1)});
      }
      if (sumo_driver) options.controllers.push_back({"sumo", ""});
      return evaluate(config, options);
    }
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}
