#include "probe_command.hpp"

#include <algorithm>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include <fmt/format.h>

#include "critic_reading.hpp"
#include "driving/decision_phase.hpp"
#include "pasac_agent.hpp"
#include "policy_probe.hpp"
#include "step_csv.hpp"
#include "run/train_config.hpp"

namespace lc::app {

namespace {

// The table's stream: the file at path, or standard output when path is empty.
class TableOut {
 public:
  explicit TableOut(const std::string& path) {
    if (path.empty()) return;
    file_.open(path, std::ios::trunc);
    if (!file_) throw std::runtime_error("--out " + path + ": cannot open for writing");
  }
  std::ostream& stream() { return file_.is_open() ? file_ : std::cout; }

 private:
  std::ofstream file_;
};

// The observation of episode at step; throws std::invalid_argument naming the episode's steps.
const TraceObservation& observation_at(const std::vector<TraceObservation>& episode, int step) {
  const auto at = std::find_if(episode.begin(), episode.end(), [&](const auto& o) { return o.step == step; });
  if (at == episode.end())
    throw std::invalid_argument(fmt::format("--step {}: episode {} has steps 0 to {}", step, episode.front().episode,
                                            episode.back().step));
  return *at;
}

// The episodes a probe reads: every one of the trace (all), or the one given (0 when none), with the NAME=VALUE
// overrides set in every state.
TraceEpisodes read_probed_episodes(const std::string& path, bool all, std::optional<int> episode,
                                   const std::vector<std::string>& overrides) {
  TraceEpisodes episodes;
  if (all)
    episodes = read_trace(path);
  else
    episodes[episode.value_or(0)] = read_trace_episode(path, episode.value_or(0));
  for (auto& [_, e] : episodes)
    for (auto& o : e)
      for (const auto& text : overrides) apply_state_override(o.state, text);
  return episodes;
}

}  // namespace

int probe(const ProbeOptions& options) {
  if (options.all_episodes && (options.episode || !options.sweeps.empty()))
    throw std::invalid_argument("--all-episodes replays every episode: give it without --episode and --sweep");
  if (options.step && options.sweeps.empty()) throw std::invalid_argument("--step is only used with --sweep");
  if (!options.step && !options.sweeps.empty()) throw std::invalid_argument("--sweep needs --step (the state to sweep)");
  const TrainConfig config = load_config(options.config_path, options.sets);
  validate(config);
  auto policy = agent::Policy::load(options.policy_path);
  const PolicyShields shields = eval_shields(config, policy);

  const TraceEpisodes episodes =
      read_probed_episodes(options.trace_path, options.all_episodes, options.episode, options.overrides);

  std::vector<ProbeRow> rows;
  if (!options.sweeps.empty()) {
    std::vector<StateSweep> sweeps;
    for (const auto& text : options.sweeps) sweeps.push_back(parse_state_sweep(text));
    rows = probe_sweeps(policy, shields, observation_at(episodes.begin()->second, *options.step), sweeps);
  } else {
    for (const auto& [_, episode] : episodes) {
      const auto more = probe_episode(policy, shields, episode);
      rows.insert(rows.end(), more.begin(), more.end());
    }
    const ReplayAgreement a = replay_agreement(rows);
    // On standard error: the table may go to standard output.
    std::cerr << fmt::format("{} steps of {} episode(s): largest |accel_sent - traced| {:.3g} m/s^2, lane change as "
                             "traced on {}; the longitudinal shield cut the actor's acceleration by more than {:g} "
                             "m/s^2 on {}\n",
                             a.rows, episodes.size(), a.max_accel_diff_mps2, a.lane_change_matches, kLargeCutMps2,
                             a.large_cuts);
  }

  TableOut table(options.out_path);
  std::ostream& out = table.stream();
  out << probe_csv_header() << "\n";
  for (const auto& r : rows) out << probe_csv_row(r) << "\n";
  if (!out) throw std::runtime_error("cannot write the probe table");
  return 0;
}

namespace {

// `agent critics --decisions`: the lane-change choice of the actor and of the critics on every decision step.
int probe_lane_choices(const CriticProbeOptions& options) {
  if (options.step || options.accel_grid != CriticProbeOptions{}.accel_grid)
    throw std::invalid_argument("--decisions reads every decision step at the actor's acceleration: give it without "
                                "--step and --accel-grid");
  if (options.all_episodes && options.episode)
    throw std::invalid_argument("--all-episodes reads every episode: give it without --episode");
  const auto agent = agent::PasacAgent::load_checkpoint(options.checkpoint_path);
  agent::Policy actor = agent->make_policy();
  const TraceEpisodes episodes =
      read_probed_episodes(options.trace_path, options.all_episodes, options.episode, options.overrides);
  TableOut table(options.out_path);
  std::ostream& out = table.stream();
  out << "episode,step";
  for (const char* name : kStateNames) out << ',' << name;
  out << ",accel_actor_mps2,p_change,v_keep,v_change,target_p_change,lambda\n";
  int decisions = 0, differ = 0, saturated = 0;
  for (const auto& [index, episode] : episodes) {
    for (const auto& o : episode) {
      StepResult obs;
      obs.episode_step = o.step;
      const int phase = steps_to_decision(obs);
      if (phase != 0 || !o.lane_change_allowed || o.traced_lane_change < 0) continue;  // < 0: the last state, no action
      const agent::LaneChoiceReading r = read_lane_choice(*agent, actor, o.state, phase);
      ++decisions;
      if ((r.p_change >= 0.5) != (r.target_p_change >= 0.5)) {
        ++differ;
        // the actor's probability of the critics' choice
        if ((r.target_p_change >= 0.5 ? r.p_change : 1.0 - r.p_change) < 0.01) ++saturated;
      }
      std::string row = fmt::format("{},{}", index, o.step);
      for (double v : o.state) {
        row += ',';
        put_exact_number(row, v);
      }
      for (double v : {r.accel_mps2, r.p_change, r.v_keep, r.v_change, r.target_p_change, agent->lambda()}) {
        row += ',';
        put_exact_number(row, v);
      }
      out << row << "\n";
    }
  }
  if (!out) throw std::runtime_error("cannot write the lane-choice table");
  std::cerr << fmt::format("{} decision steps of {} episode(s): the actor and its critics' soft-greedy target choose "
                           "differently (probability >= 0.5) on {}; on {} of those the actor gives the critics' choice "
                           "a probability below 0.01\n",
                           decisions, episodes.size(), differ, saturated);
  return 0;
}

}  // namespace

int probe_critics(const CriticProbeOptions& options) {
  if (options.decisions) return probe_lane_choices(options);
  if (options.all_episodes) throw std::invalid_argument("--all-episodes is only used with --decisions");
  if (!options.step) throw std::invalid_argument("--step is needed (the state to read), or --decisions");
  const auto agent = agent::PasacAgent::load_checkpoint(options.checkpoint_path);
  const auto episode = read_trace_episode(options.trace_path, options.episode.value_or(0));
  const TraceObservation* at = &observation_at(episode, *options.step);
  auto state = at->state;
  for (const auto& text : options.overrides) apply_state_override(state, text);
  StepResult obs;
  obs.episode_step = at->step;
  const int phase = steps_to_decision(obs);
  const auto readings =
      read_critics(*agent, state, phase, parse_grid(options.accel_grid, "--accel-grid '" + options.accel_grid + "'"));
  agent::Policy actor = agent->make_policy();
  const double actor_accel = actor.read(state, at->lane_change_allowed, phase).deterministic.accel_mps2;

  TableOut table(options.out_path);
  std::ostream& out = table.stream();
  out << "episode,step,steps_to_decision,accel_mps2,q_keep,q_change,qc_keep,qc_change,lambda,actor_accel_mps2\n";
  for (const auto& r : readings) {
    std::string row = fmt::format("{},{},{}", options.episode.value_or(0), at->step, phase);
    for (double v : {r.accel_mps2, r.q_keep, r.q_change, r.qc_keep, r.qc_change, agent->lambda(), actor_accel}) {
      row += ',';
      put_exact_number(row, v);
    }
    out << row << "\n";
  }
  if (!out) throw std::runtime_error("cannot write the critics table");
  return 0;
}

}  // namespace lc::app
