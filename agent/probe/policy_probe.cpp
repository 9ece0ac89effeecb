#include "policy_probe.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "driving/decision_phase.hpp"
#include "driving/driver.hpp"
#include "run/run_files.hpp"
#include "step_csv.hpp"

namespace lc::app {

namespace {

constexpr int kMaxProbeRows = 1000000;  // rows one sweep may ask for

// StateIndex of a state entry's name; throws naming the known names.
int state_index(const std::string& name, const std::string& what) {
  for (int i = 0; i < kStateDim; ++i)
    if (name == kStateNames[static_cast<std::size_t>(i)]) return i;
  std::string known;
  for (const char* n : kStateNames) known += std::string(known.empty() ? "" : ", ") + n;
  throw std::invalid_argument(what + ": unknown state entry '" + name + "' (one of " + known + ")");
}

// A finite number from text; throws naming what it is.
double finite_number(const std::string& text, const std::string& what) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw std::invalid_argument(what + ": '" + text + "' is not a finite number");
  return v;
}

// The policy on one state with the trace's flag and step, as eval's run_episode acts.
ProbeRow probe_state(agent::Policy& policy, const PolicyShields& shields, int episode, int step,
                     const std::array<double, kStateDim>& state, bool bridge_allowed) {
  StepResult obs;
  obs.state = state;
  obs.lane_change_allowed = bridge_allowed;
  obs.episode_step = step;
  ProbeRow row;
  row.episode = episode;
  row.step = step;
  row.state = state;
  const PolicyDriver driver(shields, policy.driving().accel_lag_alpha);
  row.steps_to_decision = steps_to_decision(obs);
  row.lane_change_allowed = driver.lane_change_allowed(obs);
  row.reading = policy.read(state, row.lane_change_allowed, row.steps_to_decision);
  row.accel_sent_mps2 = driver.sent_accel_mps2(state, row.reading.deterministic.accel_mps2);
  return row;
}

}  // namespace

TraceEpisodes read_trace(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the trace");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty file (expected a trace written by agent eval)");
  const auto names = split_csv_line(line);
  auto column = [&](const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) throw std::runtime_error(path + ": no column " + name + " (not a trace written by agent eval)");
    return static_cast<std::size_t>(it - names.begin());
  };
  const std::size_t episode_col = column("episode"), step_col = column("step");
  const std::size_t allowed_col = column("lane_change_allowed");
  const std::size_t accel_col = column("accel_commanded_mps2"), lane_col = column("lane_change_commanded");
  std::array<std::size_t, kStateDim> state_cols{};
  for (int i = 0; i < kStateDim; ++i) state_cols[static_cast<std::size_t>(i)] = column(kStateNames[static_cast<std::size_t>(i)]);

  TraceEpisodes episodes;
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    if (line.empty()) continue;
    const auto f = split_csv_line(line);
    const std::string where = path + " line " + std::to_string(line_no);
    if (f.size() != names.size())
      throw std::runtime_error(where + ": " + std::to_string(f.size()) + " fields, the header has " +
                               std::to_string(names.size()));
    TraceObservation o;
    o.episode = static_cast<int>(finite_number(f[episode_col], where + " episode"));
    o.step = static_cast<int>(finite_number(f[step_col], where + " step"));
    auto& out = episodes[o.episode];
    if (!out.empty() && o.step != out.back().step + 1)
      throw std::runtime_error(where + ": step " + std::to_string(o.step) + " of episode " + std::to_string(o.episode) +
                               " follows step " + std::to_string(out.back().step) +
                               " (an episode's rows must be consecutive)");
    for (int i = 0; i < kStateDim; ++i) {
      const auto k = static_cast<std::size_t>(i);
      o.state[k] = finite_number(f[state_cols[k]], where + " " + kStateNames[k]);
    }
    o.lane_change_allowed = finite_number(f[allowed_col], where + " lane_change_allowed") != 0.0;
    if (!out.empty()) {  // this row's action was sent from the previous observation
      out.back().traced_accel_mps2 = finite_number(f[accel_col], where + " accel_commanded_mps2");
      out.back().traced_lane_change = static_cast<int>(finite_number(f[lane_col], where + " lane_change_commanded"));
    }
    out.push_back(o);
  }
  if (episodes.empty()) throw std::runtime_error(path + ": no rows (a trace holds at least one episode)");
  return episodes;
}

std::vector<TraceObservation> read_trace_episode(const std::string& path, int episode) {
  auto episodes = read_trace(path);
  const auto it = episodes.find(episode);
  if (it == episodes.end()) {
    std::string held;
    for (const auto& [e, _] : episodes) held += (held.empty() ? "" : " ") + std::to_string(e);
    throw std::runtime_error(path + ": no rows of episode " + std::to_string(episode) + " (it holds episodes " + held + ")");
  }
  return std::move(it->second);
}

std::vector<double> parse_grid(const std::string& range, const std::string& what) {
  const auto c1 = range.find(':'), c2 = range.find(':', c1 == std::string::npos ? c1 : c1 + 1);
  if (c1 == std::string::npos || c2 == std::string::npos) throw std::invalid_argument(what + ": expected FROM:TO:COUNT");
  const double from = finite_number(range.substr(0, c1), what + " FROM");
  const double to = finite_number(range.substr(c1 + 1, c2 - c1 - 1), what + " TO");
  const double count = finite_number(range.substr(c2 + 1), what + " COUNT");
  if (count < 2 || count > 100000 || count != std::floor(count))
    throw std::invalid_argument(what + ": COUNT must be a whole number from 2 to 100000");
  const int n = static_cast<int>(count);
  std::vector<double> values;
  for (int i = 0; i < n; ++i) values.push_back(from + (to - from) * i / (n - 1));
  return values;
}

StateSweep parse_state_sweep(const std::string& text) {
  const std::string what = "--sweep '" + text + "'";
  const auto eq = text.find('=');
  if (eq == std::string::npos) throw std::invalid_argument(what + ": expected NAME=FROM:TO:COUNT");
  StateSweep sweep;
  sweep.index = state_index(text.substr(0, eq), what);
  sweep.values = parse_grid(text.substr(eq + 1), what);
  return sweep;
}

void apply_state_override(std::array<double, kStateDim>& state, const std::string& text) {
  const std::string what = "--state '" + text + "'";
  const auto eq = text.find('=');
  if (eq == std::string::npos) throw std::invalid_argument(what + ": expected NAME=VALUE");
  state[static_cast<std::size_t>(state_index(text.substr(0, eq), what))] = finite_number(text.substr(eq + 1), what);
}

std::vector<ProbeRow> probe_episode(agent::Policy& policy, const PolicyShields& shields,
                                    const std::vector<TraceObservation>& episode) {
  std::vector<ProbeRow> rows;
  for (std::size_t i = 0; i + 1 < episode.size(); ++i) {
    const auto& o = episode[i];
    ProbeRow row = probe_state(policy, shields, o.episode, o.step, o.state, o.lane_change_allowed);
    row.traced_accel_mps2 = o.traced_accel_mps2;
    row.traced_lane_change = o.traced_lane_change;
    rows.push_back(row);
  }
  return rows;
}

std::vector<ProbeRow> probe_sweeps(agent::Policy& policy, const PolicyShields& shields, const TraceObservation& at,
                                   const std::vector<StateSweep>& sweeps) {
  for (std::size_t i = 0; i < sweeps.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (sweeps[i].index == sweeps[j].index)
        throw std::invalid_argument(std::string("--sweep: ") + kStateNames[static_cast<std::size_t>(sweeps[i].index)] +
                                    " is swept twice");
  double combinations = 1.0;
  for (const auto& sweep : sweeps) combinations *= static_cast<double>(sweep.values.size());
  if (combinations > kMaxProbeRows)
    throw std::invalid_argument("--sweep: " + fmt::format("{:g}", combinations) + " combinations, at most " +
                                std::to_string(kMaxProbeRows));
  std::vector<ProbeRow> rows;
  std::vector<std::size_t> at_value(sweeps.size(), 0);  // grid position of each sweep, the last one fastest
  while (true) {
    auto state = at.state;
    for (std::size_t i = 0; i < sweeps.size(); ++i)
      state[static_cast<std::size_t>(sweeps[i].index)] = sweeps[i].values[at_value[i]];
    rows.push_back(probe_state(policy, shields, at.episode, at.step, state, at.lane_change_allowed));
    std::size_t i = sweeps.size();
    while (i > 0 && ++at_value[i - 1] == sweeps[i - 1].values.size()) at_value[--i] = 0;
    if (i == 0) return rows;
  }
}

ReplayAgreement replay_agreement(const std::vector<ProbeRow>& rows) {
  ReplayAgreement a;
  for (const auto& r : rows) {
    if (r.traced_lane_change < 0) continue;
    ++a.rows;
    a.max_accel_diff_mps2 = std::max(a.max_accel_diff_mps2, std::abs(r.accel_sent_mps2 - r.traced_accel_mps2));
    if (r.reading.deterministic.lane_change == r.traced_lane_change) ++a.lane_change_matches;
    if (r.reading.deterministic.accel_mps2 - r.accel_sent_mps2 > kLargeCutMps2) ++a.large_cuts;
  }
  return a;
}

std::string probe_csv_header() {
  std::string h = "episode,step";
  for (const char* name : kStateNames) h += std::string(",") + name;
  h += ",steps_to_decision,lane_change_allowed,accel_actor_mps2,accel_log_std,p_change,lane_change,accel_sent_mps2"
       ",traced_accel_mps2,traced_lane_change";
  return h;
}

std::string probe_csv_row(const ProbeRow& row) {
  std::string out = std::to_string(row.episode) + "," + std::to_string(row.step);
  for (double v : row.state) {
    out += ',';
    put_exact_number(out, v);
  }
  fmt::format_to(std::back_inserter(out), ",{},{},", row.steps_to_decision, row.lane_change_allowed ? 1 : 0);
  for (double v : {row.reading.deterministic.accel_mps2, row.reading.accel_log_std, row.reading.p_change}) {
    put_exact_number(out, v);
    out += ',';
  }
  fmt::format_to(std::back_inserter(out), "{},", row.reading.deterministic.lane_change);
  put_exact_number(out, row.accel_sent_mps2);
  out += ',';
  if (row.traced_lane_change >= 0) {
    put_exact_number(out, row.traced_accel_mps2);
    fmt::format_to(std::back_inserter(out), ",{}", row.traced_lane_change);
  } else {
    out += ",";
  }
  return out;
}

}  // namespace lc::app
