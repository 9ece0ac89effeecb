#include "evaluator.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include <spdlog/spdlog.h>

#include "run/bridge_link.hpp"
#include "env_client.hpp"
#include "driving/driver.hpp"
#include "driving/eval_shields.hpp"
#include "driving/reset_params.hpp"
#include "driving/training_cost.hpp"
#include "eval_metrics.hpp"
#include "policy.hpp"
#include "step_csv.hpp"
#include "run/stop_signal.hpp"

namespace lc::app {

const std::vector<std::string> kEvalColumns = {
    "density",          "controller",           "episodes",  "avg_reward",         "collision_rate",
    "avg_accel",        "avg_speed",            "avg_jerk",  "lane_changes",       "avg_cost",
    "avg_constraint_cost", "cost_limit",        "shield_capped_frac", "shield_cut_mean_mps2",
    "lane_changes_refused", "lane_changes_masked"};

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kEpisodeColumns = {
    "density",         "controller",          "episode",          "seed",          "steps",
    "return",          "cost",                "collided",         "truncated",     "lane_changes",
    "avg_speed_mps",   "avg_jerk_mps3",       "constraint_cost",  "shield_capped_steps", "shield_cut_mean_mps2",
    "lane_changes_refused", "lane_changes_masked"};

// The paper's Table rows (docs/design_choices.md, Evaluation), for eval.md.
struct PaperRow {
  double density;
  const char* controller;
  const char* values;  // avg reward | collision rate | accel | speed | jerk | lane changes
};
const PaperRow kPaperRows[] = {
    {15, "pasac_pidlag", "0.0053 | 0% | 0.078 | 14.36 | 0.315 | 137"},
    {15, "pasac", "-0.1024 | 1% | 0.073 | 14.04 | 0.415 | 146"},
    {10, "pasac_pidlag", "0.0546 | 0% | 0.082 | 14.51 | 0.290 | 82"},
    {10, "pasac", "-0.0226 | 0% | 0.076 | 14.06 | 0.329 | 78"},
    {18, "pasac_pidlag", "-0.856 | 0.75% | 0.07 | 14.17 | 0.290 (sic) | 226"},
    {18, "pasac", "-2.999 | 2.5% | 0.068 | 13.98 | 0.329 (sic) | 164"},
};

std::string b01(bool x) { return x ? "1" : "0"; }

// One row of eval.csv, kEvalColumns order.
std::vector<std::string> eval_csv_row(const EvalRow& row) {
  return {csv_number(row.density_veh_per_km),     row.controller,
          std::to_string(row.episodes),           csv_number(row.avg_reward),
          csv_number(row.collision_rate),         csv_number(row.avg_accel_mps2),
          csv_number(row.avg_speed_mps),          csv_number(row.avg_jerk_mps3),
          std::to_string(row.lane_changes),       csv_number(row.avg_cost),
          csv_number(row.avg_constraint_cost),    csv_number(row.cost_limit),
          csv_number(row.shield_capped_frac),     csv_number(row.shield_cut_mean_mps2),
          std::to_string(row.lane_changes_refused), std::to_string(row.lane_changes_masked)};
}

// What one bridge thread produces for one (density, controller).
struct ThreadResult {
  std::unique_ptr<EvalAccumulator> metrics;
  std::map<std::int64_t, std::vector<std::string>> episode_rows;           // by episode
  std::map<std::int64_t, std::vector<std::string>> traces;                 // step_csv rows, by episode
};

class Evaluator {
 public:
  Evaluator(const TrainConfig& config, const EvalOptions& options) : config_(config), options_(options) {}

  int run() {
    fs::create_directories(fs::path(options_.out_dir) / "traces");
    connect();
    const std::string eval_csv = (fs::path(options_.out_dir) / "eval.csv").string();
    CsvRows table;  // every row of eval.csv, earlier evaluations' included
    const auto start = std::chrono::steady_clock::now();
    for (double density : config_.eval.densities) {
      for (const auto& controller : options_.controllers) {
        if (stop_requested()) break;
        const EvalRow row = run_cell(density, controller);
        table = merge_csv_rows(eval_csv, kEvalColumns, {eval_csv_row(row)}, 2);
        const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        spdlog::info("density {} {}: {} episodes, {} steps, avg reward {:.4f}, collisions {:.2f}%, speed {:.2f} m/s, "
                     "jerk {:.3f} m/s^3, lane changes {} ({} refused, {} masked), cost {:.2f} (constraint {:.2f}), "
                     "shield capped {:.2f}% of steps ({:.0f} s so far)",
                     row.density_veh_per_km, row.controller, row.episodes, row.steps, row.avg_reward,
                     100.0 * row.collision_rate, row.avg_speed_mps, row.avg_jerk_mps3, row.lane_changes,
                     row.lane_changes_refused, row.lane_changes_masked, row.avg_cost, row.avg_constraint_cost,
                     100.0 * row.shield_capped_frac, wall);
      }
    }
    write_markdown(table);
    for (auto& link : links_)
      if (link.up()) link.client().close();
    if (reruns_ > 0) spdlog::warn("{} episodes were interrupted by a bridge failure and re-run from their seeds", reruns_.load());
    return stop_requested() ? 130 : 0;
  }

 private:
  void connect() {
    if (options_.bridges.empty()) throw std::invalid_argument("no --bridge given");
    if (options_.controllers.empty()) throw std::invalid_argument("no controller given (--policy or --sumo-driver)");
    for (const auto& b : options_.bridges) {
      links_.emplace_back(b, "agent-eval", config_.connection);
      cost_rules_ = cost_rules(config_, links_.back().connect_now().ttc_threshold_s);
    }
    // Refuse unreadable policy files before any episode runs, and say which shield and lane-change mode each
    // acts with (a policy's own, from training; SUMO's driver keeps SUMO's default mode).
    for (const auto& c : options_.controllers) {
      if (c.policy_path.empty()) {
        spdlog::info("{}: SUMO's driver, SUMO's default lane-change mode", c.label);
        continue;
      }
      const agent::Policy policy = agent::Policy::load(c.policy_path);
      const PolicyShields shields = eval_shields(config_, policy);
      const agent::ShieldSettings& s = shields.lane_change;
      if (s.enabled)
        spdlog::info("{}: lane-change shield on (target-lane gaps >= {} m, TTCs >= {} s)", c.label, s.min_gap_m,
                     s.min_ttc_s);
      else
        spdlog::info("{}: lane-change shield off", c.label);
      const agent::LongitudinalShieldSettings& ls = shields.longitudinal;
      if (ls.enabled)
        spdlog::info("{}: longitudinal shield on (speed bound: braking at {} m/s^2 matches the leader {} m behind it)",
                     c.label, ls.brake_mps2, ls.min_gap_m);
      else if (policy.driving().longitudinal_shield.enabled)
        spdlog::info("{}: longitudinal shield off (eval.longitudinal_shield = off: trained with one, evaluated without)",
                     c.label);
      spdlog::info("{}: ego lane-change mode {}, actuator lag {} (the policy's, from training)", c.label,
                   policy.ego_lane_change_mode(), policy.driving().accel_lag_alpha);
      spdlog::info("{}: phase input {} (the policy's, from training)", c.label,
                   agent::phase_input_name(policy.heads().phase_input));
      if (config_.env.ego_lane_change_mode != 0 && config_.env.ego_lane_change_mode != policy.ego_lane_change_mode())
        spdlog::warn("{}: env.ego_lane_change_mode {} of the config is not used: a policy is evaluated with the mode "
                     "it was trained with", c.label, config_.env.ego_lane_change_mode);
    }
  }

  EvalRow run_cell(double density, const EvalController& controller) {
    const std::size_t n = links_.size();
    std::vector<ThreadResult> results(n);
    std::vector<std::exception_ptr> errors(n);
    std::vector<std::thread> threads;
    for (std::size_t k = 0; k < n; ++k) {
      results[k].metrics = std::make_unique<EvalAccumulator>(density, controller.label);
      threads.emplace_back([&, k] {
        try {
          run_episodes(links_[k], density, controller, k, n, results[k]);
        } catch (...) {
          errors[k] = std::current_exception();
        }
      });
    }
    for (auto& t : threads) t.join();
    for (auto& e : errors)
      if (e) std::rethrow_exception(e);
    EvalAccumulator total(density, controller.label);
    std::map<std::int64_t, std::vector<std::string>> episode_rows;  // by episode
    std::map<std::int64_t, std::vector<std::string>> traces;
    for (auto& r : results) {
      total.merge(*r.metrics);
      episode_rows.merge(r.episode_rows);
      traces.merge(r.traces);
    }
    CsvRows episodes;
    for (const auto& [_, row] : episode_rows) episodes.push_back(row);
    merge_csv_rows((fs::path(options_.out_dir) / "eval_episodes.csv").string(), kEpisodeColumns, episodes, 2);
    char name[128];
    std::snprintf(name, sizeof(name), "traces/%s_d%g.csv", controller.label.c_str(), density);
    const fs::path trace_path = fs::path(options_.out_dir) / name;
    std::ofstream trace_csv(trace_path, std::ios::trunc);
    trace_csv << step_csv_header() << "\n";
    for (const auto& [_, rows] : traces)
      for (const auto& row : rows) trace_csv << row << "\n";
    if (!trace_csv) throw std::runtime_error("cannot write " + trace_path.string());
    EvalRow row = total.row();
    // d belongs to a learned policy trained against a cost (the config's algorithm says which); SUMO's driver has none.
    if (!controller.policy_path.empty() && config_.agent.uses_cost()) row.cost_limit = config_.agent.pid.cost_limit;
    return row;
  }

  // Episodes first, first + stride, ... on one bridge.
  // The first observation of an episode: a reset, or after a bridge failure a reconnect and reset (blocking,
  // up to connection.unreachable_limit_s). nullopt when a stop was requested meanwhile.
  std::optional<StepResult> start_episode(BridgeLink& link, const ResetParams& params) {
    if (link.up()) {
      try {
        return link.client().reset(params);
      } catch (const EnvError& e) {
        if (!is_bridge_failure(e)) throw;
        spdlog::warn("bridge {} failed during reset (seed {}): {}; reconnecting", link.address(), params.seed, e.what());
        link.fail(e.what());
      }
    }
    auto obs = link.revive_blocking(params, [] { return stop_requested(); });
    if (obs) spdlog::info("bridge {} serving again after {:.1f} s down", link.address(), link.last_outage_s());
    return obs;
  }

  void run_episodes(BridgeLink& link, double density, const EvalController& controller, std::size_t first,
                    std::size_t stride, ThreadResult& out) {
    std::optional<agent::Policy> policy;
    if (!controller.policy_path.empty()) policy = agent::Policy::load(controller.policy_path);
    const PolicyShields shields = policy ? eval_shields(config_, *policy) : PolicyShields{};
    for (auto j = static_cast<std::int64_t>(first); j < config_.eval.episodes && !stop_requested();
         j += static_cast<std::int64_t>(stride)) {
      const ResetParams params = policy_reset_params(config_, config_.eval.seed_base + static_cast<std::uint64_t>(j),
                                                     density, policy ? &*policy : nullptr);
      // An episode a bridge failure cuts short is run again from the start, with the same seed.
      while (!stop_requested()) {
        try {
          if (run_episode(link, params, j, policy, shields, density, controller, out)) break;
        } catch (const EnvError& e) {
          if (!is_bridge_failure(e)) throw;
          spdlog::warn("bridge {} failed during episode {} (seed {}): {}; re-running the episode", link.address(), j,
                       params.seed, e.what());
          link.fail(e.what());
          ++reruns_;
        }
      }
    }
  }

  // Runs episode j to its end and records it; false when a stop was requested before it began.
  bool run_episode(BridgeLink& link, const ResetParams& params, std::int64_t j, std::optional<agent::Policy>& policy,
                   const PolicyShields& shields, double density, const EvalController& controller, ThreadResult& out) {
    agent::Rng unused_rng(0);  // deterministic acting draws nothing
    std::optional<PolicyActor> actor;
    if (policy) actor.emplace(*policy, ActMode::kDeterministic, unused_rng);
    const PolicyDriver driver(shields, params.accel_lag_alpha);
    out.traces.erase(j);
    const auto first = start_episode(link, params);
    if (!first) return false;
    StepResult obs = *first;
    EvalAccumulator episode(density, controller.label);  // this episode alone
    episode.begin_episode(obs);
    // The trace is kept for the first eval.trace_episodes episodes and, with eval.trace_collisions, for every
    // episode that ends in a collision (known only at its end, so every episode's rows are held until then).
    std::vector<std::string> trace{step_csv_row(static_cast<int>(j), params.seed, Action{}, obs)};
    double cost = 0.0;             // TTC cost of the episode
    InterventionCounts counted;    // what the shields and SUMO did in the episode
    while (true) {
      std::optional<DrivenAction> driven;  // none for SUMO's driver, whose actions the bridge ignores
      if (actor) driven = driver.choose(obs, *actor);
      const Action action = driven ? driven->sent : Action{};
      const StepResult r = link.client().step(action);
      const StepInterventions interventions = step_interventions(driven ? &*driven : nullptr, r);
      episode.add_step(r, training_step_cost(cost_rules_, obs.state, r), interventions);
      counted.add(interventions);
      cost += r.cost;
      trace.push_back(step_csv_row(static_cast<int>(j), params.seed, action, r));
      if (r.terminated || r.truncated) {
        const EvalRow e = episode.row();
        if (j < config_.eval.trace_episodes || (config_.eval.trace_collisions && e.collision_rate > 0))
          out.traces[j] = std::move(trace);
        out.episode_rows[j] = {csv_number(density), controller.label, std::to_string(j), std::to_string(params.seed),
                               std::to_string(e.steps), csv_number(e.avg_reward * static_cast<double>(e.steps)),
                               csv_number(cost), b01(e.collision_rate > 0), b01(r.truncated),
                               std::to_string(e.lane_changes), csv_number(e.avg_speed_mps), csv_number(e.avg_jerk_mps3),
                               csv_number(e.avg_constraint_cost), std::to_string(counted.shield_capped_steps),
                               csv_number(counted.shield_cut_mean_mps2()), std::to_string(counted.lane_changes_refused),
                               std::to_string(counted.lane_changes_masked)};
        out.metrics->merge(episode);
        return true;
      }
      obs = r;
    }
  }

  // eval.md: every row of eval.csv in table order (density, then controller), each followed by the
  // paper's row for the same density and algorithm.
  void write_markdown(CsvRows table) const {
    std::sort(table.begin(), table.end(), [](const auto& a, const auto& b) {
      const double da = std::stod(a[0]), db = std::stod(b[0]);
      return da != db ? da < db : a[1] < b[1];
    });
    std::ostringstream md;
    md << "| density (veh/km) | controller | source | episodes | avg reward | collision rate | avg accel (m/s^2) "
          "| avg speed (m/s) | avg jerk (m/s^3) | lane changes | avg cost | avg constraint cost | cost limit "
          "| shield capped | shield cut (m/s^2) | lane changes refused | lane changes masked |\n";
    md << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    char buf[512];
    // A cell of the later columns: the number in format (times scale), empty where it is nan (no cost limit, or a
    // row from an evaluation before the column existed).
    const auto cell = [](const std::string& text, const char* format, double scale) {
      const double v = std::stod(text);
      if (std::isnan(v)) return std::string();
      char out[64];
      std::snprintf(out, sizeof(out), format, scale * v);
      return std::string(out);
    };
    for (const auto& r : table) {
      const double density = std::stod(r[0]);
      std::snprintf(buf, sizeof(buf), "| %g | %s | ours | %s | %.4f | %.2f%% | %.3f | %.2f | %.3f | %s |", density,
                    r[1].c_str(), r[2].c_str(), std::stod(r[3]), 100.0 * std::stod(r[4]), std::stod(r[5]),
                    std::stod(r[6]), std::stod(r[7]), r[8].c_str());
      md << buf << " " << cell(r[9], "%.2f", 1.0) << " | " << cell(r[10], "%.2f", 1.0) << " | "
         << cell(r[11], "%g", 1.0) << " | " << cell(r[12], "%.2f%%", 100.0) << " | " << cell(r[13], "%.3f", 1.0)
         << " | " << cell(r[14], "%.0f", 1.0) << " | " << cell(r[15], "%.0f", 1.0) << " |\n";
      for (const auto& p : kPaperRows)
        if (p.density == density && r[1] == p.controller)
          md << "| " << p.density << " | " << p.controller << " | paper | 400 | " << p.values << " | | | | | | | |\n";
    }
    std::ofstream out(fs::path(options_.out_dir) / "eval.md", std::ios::trunc);
    out << md.str();
  }

  TrainConfig config_;
  EvalOptions options_;
  std::vector<BridgeLink> links_;  // one per bridge, each driven by its own thread during a cell
  std::atomic<int> reruns_{0};     // episodes re-run after a bridge failure
  CostRules cost_rules_;           // the constraint cost of eval_episodes.csv and eval.csv (the training cost's rules)
};

}  // namespace

int evaluate(const TrainConfig& config, const EvalOptions& options) {
  install_stop_signals();
  Evaluator evaluator(config, options);
  return evaluator.run();
}

}  // namespace lc::app
