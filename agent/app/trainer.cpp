// The training loop, top to bottom: connect, set up the run folder, then step the environments and take
// gradient steps, logging episodes and progress and saving checkpoints, until total_steps or a signal.
//
// With train.overlap (default) the gradient steps run on a learner thread while this thread steps the
// environments with a copy of the actor that the learner refreshes after every gradient step; the
// learner never falls more than one gradient step behind the updates_per_step ratio. Without overlap
// everything runs on one thread, and the same seed gives the same run.
#include "trainer.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "blas_kernel.hpp"
#include "run/bridge_link.hpp"
#include "run/checkpoint_writer.hpp"
#include "env_client.hpp"
#include "json_codec.hpp"
#include "driving/decision_phase.hpp"
#include "driving/driver.hpp"
#include "driving/reset_params.hpp"
#include "driving/training_cost.hpp"
#include "pasac_agent.hpp"
#include "run/stop_signal.hpp"

namespace lc::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Bookkeeping of one running episode.
struct EpisodeStats {
  std::uint64_t index = 0;     // episode number within the run (decides its seed)
  std::uint64_t seed = 0;      // env seed
  std::int64_t length = 0;     // steps so far
  double ret = 0.0;            // return with all five reward terms
  double train_ret = 0.0;      // return of the training reward
  double cost = 0.0;           // undiscounted training cost (driving/training_cost.hpp), what the Lagrangian sees
  double ttc_cost = 0.0;       // undiscounted TTC cost, the bridge's
  std::int64_t lane_changes = 0;  // lane changes executed
  double speed_sum_mps = 0.0;  // sum of ego speeds, m/s
  bool collided = false;       // ego collided
  InterventionCounts interventions;  // what the shields and SUMO did to the episode's actions
};

// One bridge and the episode running on it.
struct Worker {
  BridgeLink link;                    // connection to the bridge (reconnects after a failure)
  StepResult obs;                     // last observation
  EpisodeStats episode;               // running episode (valid while link.up())
  std::optional<std::uint64_t> next_index;  // episode index reserved for the reset after a failure
};

// A transition waiting for the learner thread.
struct PendingTransition {
  std::array<double, kStateDim> state{};       // s
  std::array<double, kStateDim> next_state{};  // s'
  double accel_mps2 = 0.0;                     // a_c
  int lane_change = 0;                         // a_d
  double reward = 0.0, cost = 0.0;             // r, c
  bool terminated = false, allowed = true, next_allowed = true;
  int steps_to_decision = 0, next_steps_to_decision = 0;  // env steps from s / s' to the next decision step
  bool episode_end = false;                    // s' ends an episode with episode_cost
  double episode_cost = 0.0;                   // cost of that episode
};

// Windowed means of recent episodes for progress lines.
struct RecentEpisodes {
  std::deque<EpisodeStats> items;  // newest last
  std::size_t capacity = 20;       // episodes kept
  void add(const EpisodeStats& e) {
    items.push_back(e);
    if (items.size() > capacity) items.pop_front();
  }
  template <class F>
  double mean(F f) const {
    if (items.empty()) return std::nan("");
    double s = 0;
    for (const auto& e : items) s += f(e);
    return s / static_cast<double>(items.size());
  }
};

void write_text_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

const std::vector<std::string> kEpisodeColumns = {
    "episode", "global_step", "bridge", "seed", "length", "return", "train_return", "cost",
    "collided", "truncated", "lane_changes", "avg_speed_mps", "wall_time_s", "interrupted",
    "ttc_cost", "shield_capped_steps", "shield_cut_mean_mps2", "lane_changes_refused", "lane_changes_masked"};

const std::vector<std::string> kProgressColumns = {
    "global_step", "wall_time_s", "grad_steps", "episodes", "charts/SPS", "charts/episodic_return",
    "charts/episodic_train_return", "charts/episodic_cost", "charts/episodic_length", "charts/collision_rate",
    "losses/qf1_loss", "losses/qf2_loss", "losses/qc_loss", "losses/qf1_values", "losses/qc_values",
    "losses/actor_loss", "losses/loss_r", "losses/loss_c", "losses/logp_c", "losses/entropy_d",
    "losses/std_mean", "lagrangian/lambda", "lagrangian/Jc"};

class Trainer {
 public:
  Trainer(const TrainConfig& config, const TrainOptions& options)
      : config_(config),
        options_(options),
        driver_({config.shield.lane_change, config.shield.longitudinal}, config.env.accel_lag_alpha) {}

  int run() {
    connect_bridges();
    setup_run_folder();
    create_agent();
    start_episodes();
    install_stop_signals();
    int status = 0;
    try {
      if (config_.train.overlap) start_learner();
      loop();
      status = stop_requested() ? 130 : 0;
    } catch (const BridgeUnreachable& e) {
      log_->error("training stopped: {}; bring the bridge back, then continue with --resume {}", e.what(),
                  run_dir_.string());
      status = 1;
    } catch (const std::exception& e) {
      if (stop_requested()) {
        log_->info("interrupted during a request: {}", e.what());
        status = 130;
      } else {
        log_->error("training stopped: {}", e.what());
        status = 1;
      }
    }
    stop_learner();
    finish(status);
    return status;
  }

 private:
  // --- setup -------------------------------------------------------------------------------------
  void setup_run_folder() {
    run_dir_ = options_.run_dir;
    fs::create_directories(run_dir_ / "checkpoints");
    auto console = std::make_shared<spdlog::sinks::stdout_color_sink_mt>();
    auto file = std::make_shared<spdlog::sinks::basic_file_sink_mt>((run_dir_ / "train.log").string(), false);
    log_ = std::make_shared<spdlog::logger>("train", spdlog::sinks_init_list{console, file});
    log_->set_pattern("[%Y-%m-%d %H:%M:%S] %v");
    log_->flush_on(spdlog::level::info);
    writer_ = std::make_unique<CheckpointWriter>([this](const CheckpointWriteResult& r) { checkpoint_written(r); });
    if (options_.resume) remove_partial_checkpoints();
    write_text_file(run_dir_ / "config.toml", to_toml(config_));
    log_->info("run folder {} ({}, {} steps, seed {}, reward {} r_collision)", run_dir_.string(),
               agent::algorithm_name(config_.agent.algorithm), config_.train.total_steps, config_.train.seed,
               training_reward_includes_collision(config_) ? "with" : "without");
    log_->info("{}", platform::blas_core_description());
    platform::record_run_blas_core(run_dir_.string());  // the kernels a resume keeps (a run from before it: from now)
  }

  void connect_bridges() {
    if (options_.bridges.empty()) throw std::invalid_argument("no --bridge given");
    for (const auto& b : options_.bridges) {
      Worker w{BridgeLink(b, "agent-train", config_.connection), {}, {}, {}};
      spec_ = w.link.connect_now();
      spdlog::info("bridge {}: {}, sublane {}", w.link.address(), spec_.sumo_version, spec_.sublane);
      workers_.push_back(std::move(w));
    }
    cost_rules_ = cost_rules(config_, spec_.ttc_threshold_s);
  }

  void create_agent() {
    agent::PasacConfig pc = config_.agent;
    pc.seed = config_.train.seed;
    const auto low = state_low(spec_), high = state_high(spec_);
    agent_ = std::make_unique<agent::PasacAgent>(pc, std::vector<double>(low.begin(), low.end()),
                                                 std::vector<double>(high.begin(), high.end()), driving_settings(config_));
    if (options_.resume) {
      const fs::path ckpt = run_dir_ / kLatestCheckpoint;
      agent_->restore_checkpoint(ckpt.string());
      log_->info("resumed {} at env step {}, gradient step {}, episode {} (replay buffer {} transitions)",
                 ckpt.string(), agent_->env_steps(), agent_->grad_steps(), agent_->episodes(),
                 agent_->buffer().size());
      // Rows logged after the checkpoint (a killed run) would be logged again: drop them.
      for (const char* table : {"episodes.csv", "progress.csv"}) {
        const std::size_t dropped = drop_rows_after((run_dir_ / table).string(), "global_step", agent_->env_steps());
        if (dropped > 0) log_->info("{}: dropped {} rows logged after the checkpoint", table, dropped);
      }
      // A run from before the intervention columns: its rows read nan there, new rows carry them.
      const std::size_t padded = extend_csv_columns((run_dir_ / "episodes.csv").string(), kEpisodeColumns);
      if (padded > 0)
        log_->info("episodes.csv: written before its last columns existed; its header gains them and its {} rows read "
                   "{} there", padded, kMissingCsvValue);
    }
    // Opened after the rows past the checkpoint are gone (appended to on resume).
    episodes_csv_ = std::make_unique<CsvTable>((run_dir_ / "episodes.csv").string(), kEpisodeColumns);
    progress_csv_ = std::make_unique<CsvTable>((run_dir_ / "progress.csv").string(), kProgressColumns);
    env_steps_ = agent_->env_steps();
    grad_steps_ = agent_->grad_steps();
    next_episode_ = agent_->episodes();
    acting_policy_ = agent_->make_policy();
    act_rng_ = agent::Rng(config_.train.seed * 7919 + env_steps_);
    learner_actor_ = std::make_unique<LearnerActor>(*agent_);
    policy_actor_ = std::make_unique<PolicyActor>(acting_policy_, ActMode::kRandom, act_rng_);
  }

  void start_episodes() {
    rr_ = static_cast<std::size_t>(env_steps_ % workers_.size());
    for (auto& w : workers_) begin_episode(w);
  }

  std::uint64_t episode_seed(std::uint64_t index) const { return config_.train.seed * kTrainSeedStride + index; }

  // Starts the next episode on w; a bridge failure leaves w down with the episode's index reserved.
  void begin_episode(Worker& w) {
    const std::uint64_t index = w.next_index ? *w.next_index : next_episode_++;
    w.next_index.reset();
    try {
      w.obs = w.link.client().reset(training_reset_params(config_, episode_seed(index)));
    } catch (const EnvError& e) {
      if (!is_bridge_failure(e)) throw;
      w.next_index = index;
      bridge_failed(w, "reset", e.what());
      return;
    }
    start_stats(w, index);
  }

  void start_stats(Worker& w, std::uint64_t index) {
    w.episode = EpisodeStats{};
    w.episode.index = index;
    w.episode.seed = episode_seed(index);
  }

  // A failed bridge: logs it, drops its connection and schedules a reconnect.
  void bridge_failed(Worker& w, const char* during, const std::string& what) {
    log_->warn("bridge {} failed during {} at env step {}: {}; reconnecting (the run ends if it is down for {:g} s)",
               w.link.address(), during, static_cast<std::uint64_t>(env_steps_), what,
               config_.connection.unreachable_limit_s);
    w.link.fail(what);
    ++bridge_failures_;
  }

  // The running episode of w is cut short by its bridge: logged as interrupted (its transitions stay in
  // the replay buffer; the Lagrangian's Jc does not count it).
  void interrupt_episode(Worker& w, const std::string& what) {
    const EpisodeStats& e = w.episode;
    episodes_csv_->write_row(episode_row(w, env_steps_, false, true));
    ++episodes_interrupted_;
    bridge_failed(w, "step", what + " (episode " + std::to_string(e.index) + " interrupted after " +
                                 std::to_string(e.length) + " steps)");
  }

  // Polls the reconnects of down bridges; a bridge that is back starts its reserved episode.
  void revive_workers() {
    for (auto& w : workers_) {
      if (w.link.up()) continue;
      if (!w.next_index) w.next_index = next_episode_++;
      const auto obs = w.link.poll_revive(training_reset_params(config_, episode_seed(*w.next_index)));
      if (!obs) continue;
      log_->info("bridge {} serving again after {:.1f} s down (reconnection {})", w.link.address(),
                 w.link.last_outage_s(), w.link.reconnections());
      w.obs = *obs;
      start_stats(w, *w.next_index);
      w.next_index.reset();
    }
  }

  // The next bridge in turn that is up, or nullptr when all are down.
  Worker* next_worker() {
    for (std::size_t k = 0; k < workers_.size(); ++k) {
      Worker& w = workers_[rr_ % workers_.size()];
      rr_ = (rr_ + 1) % workers_.size();
      if (w.link.up()) return &w;
    }
    return nullptr;
  }

  // The episodes.csv row of w's episode, logged at global_step.
  std::vector<std::string> episode_row(const Worker& w, std::uint64_t global_step, bool truncated, bool interrupted) const {
    const EpisodeStats& e = w.episode;
    const InterventionCounts& i = e.interventions;
    return {std::to_string(e.index), std::to_string(global_step), w.link.address(), std::to_string(e.seed),
            std::to_string(e.length), csv_number(e.ret), csv_number(e.train_ret), csv_number(e.cost),
            e.collided ? "1" : "0", truncated ? "1" : "0", std::to_string(e.lane_changes),
            csv_number(e.length > 0 ? e.speed_sum_mps / static_cast<double>(e.length) : 0.0),
            csv_number(seconds_since(start_time_)), interrupted ? "1" : "0", csv_number(e.ttc_cost),
            std::to_string(i.shield_capped_steps), csv_number(i.shield_cut_mean_mps2()),
            std::to_string(i.lane_changes_refused), std::to_string(i.lane_changes_masked)};
  }

  // --- the loop ----------------------------------------------------------------------------------
  void loop() {
    const std::int64_t total = config_.train.total_steps;
    last_log_time_ = start_time_ = Clock::now();
    last_log_step_ = static_cast<std::int64_t>(env_steps_);
    while (static_cast<std::int64_t>(env_steps_) < total && !stop_requested()) {
      revive_workers();
      Worker* worker = next_worker();
      if (worker == nullptr) {  // every bridge is down: wait for a reconnect
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        continue;
      }
      Worker& w = *worker;
      const DrivenAction action = choose_action(w.obs);
      StepResult next;
      try {
        next = w.link.client().step(action.sent);
      } catch (const EnvError& e) {
        if (!is_bridge_failure(e)) throw;
        interrupt_episode(w, e.what());
        continue;
      }
      record_step(w, action, next);
      const std::uint64_t step = ++env_steps_;
      if (config_.train.overlap)
        wait_for_learner();
      else
        learn_inline();
      if (static_cast<std::int64_t>(step) % config_.train.log_every_steps == 0) log_progress();
      if (config_.train.checkpoint_every_steps > 0 &&
          static_cast<std::int64_t>(step) % config_.train.checkpoint_every_steps == 0)
        save_checkpoint(true);
    }
  }

  bool learning() const { return static_cast<std::int64_t>(env_steps_) >= config_.agent.learning_starts; }

  // The action from obs (driving/driver.hpp): the policy's, sampled, or uniform random before learning starts, under
  // the lane-change shield's mask and the longitudinal shield's cap. Single-threaded, the learner's own actor and
  // action RNG act; with overlap, the actor copy and its RNG, under policy_mu_.
  DrivenAction choose_action(const StepResult& obs) {
    const ActMode mode = learning() ? ActMode::kStochastic : ActMode::kRandom;
    if (!config_.train.overlap) {
      learner_actor_->set_mode(mode);
      return driver_.choose(obs, *learner_actor_);
    }
    policy_actor_->set_mode(mode);
    std::lock_guard lock(policy_mu_);
    return driver_.choose(obs, *policy_actor_);
  }

  // Queues the transition for the learner and accounts the episode. A step the longitudinal shield capped
  // stores the executed or the proposed acceleration (shield.longitudinal_replay) and loses
  // shield.longitudinal_penalty per m/s^2 of the cut.
  void record_step(Worker& w, const DrivenAction& action, const StepResult& next) {
    PendingTransition t;
    t.state = w.obs.state;
    t.next_state = next.state;
    const double executed_mps2 = std::clamp(action.sent.accel_mps2, kAccelMinMps2, kAccelMaxMps2);
    const double proposed_mps2 = std::clamp(action.proposed.accel_mps2, kAccelMinMps2, kAccelMaxMps2);
    t.accel_mps2 = config_.shield.longitudinal_replay == ShieldReplay::kProposed ? proposed_mps2 : executed_mps2;
    t.lane_change = action.allowed ? action.sent.lane_change : 0;
    t.reward = training_reward_includes_collision(config_) ? next.reward : next.reward - next.terms.r_collision;
    t.reward -= config_.shield.longitudinal_penalty * std::max(0.0, proposed_mps2 - executed_mps2);
    t.cost = training_step_cost(cost_rules_, w.obs.state, next);
    t.terminated = next.terminated;
    t.allowed = action.allowed;
    t.next_allowed = driver_.lane_change_allowed(next);
    t.steps_to_decision = action.steps_to_decision;
    t.next_steps_to_decision = steps_to_decision(next);

    EpisodeStats& e = w.episode;
    ++e.length;
    e.ret += next.reward;
    e.train_ret += t.reward;
    e.cost += t.cost;
    e.ttc_cost += next.cost;
    e.interventions.add(step_interventions(&action, next));
    e.speed_sum_mps += next.ego_speed_mps;
    if (next.lane_change_executed) ++e.lane_changes;
    if (next.collided) e.collided = true;
    const bool done = next.terminated || next.truncated;
    t.episode_end = done;
    t.episode_cost = e.cost;
    {
      std::lock_guard lock(queue_mu_);
      pending_.push_back(t);
    }
    if (!done) {
      w.obs = next;
      return;
    }
    recent_.add(e);
    ++episodes_finished_;
    episodes_csv_->write_row(episode_row(w, env_steps_ + 1, next.truncated, false));
    begin_episode(w);
  }

  // Moves pending transitions into the agent (caller holds agent_mu_ or runs single-threaded).
  void drain_pending() {
    std::deque<PendingTransition> batch;
    {
      std::lock_guard lock(queue_mu_);
      batch.swap(pending_);
    }
    for (const auto& t : batch) {
      agent::Transition tr;
      tr.state = t.state;
      tr.next_state = t.next_state;
      tr.accel_mps2 = t.accel_mps2;
      tr.lane_change = t.lane_change;
      tr.reward = t.reward;
      tr.cost = t.cost;
      tr.terminated = t.terminated;
      tr.lane_change_allowed = t.allowed;
      tr.next_lane_change_allowed = t.next_allowed;
      tr.steps_to_decision = t.steps_to_decision;
      tr.next_steps_to_decision = t.next_steps_to_decision;
      agent_->observe(tr);
      if (t.episode_end) agent_->record_episode_cost(t.episode_cost);
    }
  }

  // Gradient steps owed after env_steps environment steps.
  std::uint64_t updates_due(std::uint64_t env_steps) const {
    const auto starts = static_cast<std::uint64_t>(config_.agent.learning_starts);
    if (env_steps < starts) return 0;
    return static_cast<std::uint64_t>(std::floor(static_cast<double>(env_steps - starts) * config_.train.updates_per_step));
  }

  void learn_inline() {
    drain_pending();
    while (grad_steps_ < updates_due(env_steps_)) {
      if (agent_->can_update()) last_metrics_ = agent_->update();
      ++grad_steps_;  // a step without a full batch (resume without the buffer) is skipped
    }
  }

  // --- learner thread ----------------------------------------------------------------------------
  void start_learner() {
    learner_ = std::thread([this] {
      try {
        learner_loop();
      } catch (const std::exception& e) {
        std::lock_guard lock(progress_mu_);
        learner_error_ = e.what();
        learner_failed_ = true;
        progress_cv_.notify_all();
      }
    });
  }

  void learner_loop() {
    while (!learner_quit_) {
      {
        std::unique_lock lock(progress_mu_);
        progress_cv_.wait(lock, [&] { return learner_quit_ || grad_steps_ < updates_due(env_steps_); });
        if (learner_quit_) return;
      }
      std::lock_guard agent_lock(agent_mu_);
      drain_pending();
      if (!agent_->can_update()) {
        // Not a batch yet (only after a resume without the buffer): count the step as skipped.
        std::lock_guard lock(progress_mu_);
        ++grad_steps_;
        progress_cv_.notify_all();
        continue;
      }
      const agent::UpdateMetrics m = agent_->update();
      {
        std::lock_guard lock(policy_mu_);
        agent_->copy_policy_to(acting_policy_);
      }
      std::lock_guard lock(progress_mu_);
      last_metrics_ = m;
      ++grad_steps_;
      progress_cv_.notify_all();
    }
  }

  // Blocks while the learner is more than one gradient step behind.
  void wait_for_learner() {
    std::unique_lock lock(progress_mu_);
    progress_cv_.notify_all();
    progress_cv_.wait(lock, [&] {
      return learner_failed_ || stop_requested() || grad_steps_ + 1 >= updates_due(env_steps_);
    });
    if (learner_failed_) throw std::runtime_error("learner thread: " + learner_error_);
  }

  void stop_learner() {
    if (!learner_.joinable()) return;
    {
      std::lock_guard lock(progress_mu_);
      learner_quit_ = true;
      progress_cv_.notify_all();
    }
    learner_.join();
  }

  // --- logging and checkpoints -------------------------------------------------------------------
  template <class F>
  static double seconds_waiting(F&& f) {
    const auto t = Clock::now();
    f();
    return seconds_since(t);
  }

  static double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
  }

  void log_progress() {
    agent::UpdateMetrics m;
    std::uint64_t grad_steps;
    {
      std::lock_guard lock(progress_mu_);
      m = last_metrics_;
      grad_steps = grad_steps_;
    }
    const auto step = static_cast<std::int64_t>(env_steps_);
    const double dt = seconds_since(last_log_time_);
    const double sps = dt > 0 ? static_cast<double>(step - last_log_step_) / dt : 0.0;
    last_log_time_ = Clock::now();
    last_log_step_ = step;
    const double ret = recent_.mean([](const EpisodeStats& e) { return e.ret; });
    const double train_ret = recent_.mean([](const EpisodeStats& e) { return e.train_ret; });
    const double cost = recent_.mean([](const EpisodeStats& e) { return e.cost; });
    const double length = recent_.mean([](const EpisodeStats& e) { return static_cast<double>(e.length); });
    const double collisions = recent_.mean([](const EpisodeStats& e) { return e.collided ? 1.0 : 0.0; });
    const bool pid = config_.agent.uses_cost();
    progress_csv_->write_row({std::to_string(step), csv_number(seconds_since(start_time_)), std::to_string(grad_steps),
                              std::to_string(episodes_finished_), csv_number(sps), csv_number(ret),
                              csv_number(train_ret), csv_number(cost), csv_number(length), csv_number(collisions),
                              csv_number(m.critic.qf1_loss), csv_number(m.critic.qf2_loss),
                              csv_number(m.critic.qc_loss), csv_number(m.critic.q1_mean),
                              csv_number(m.critic.qc_mean), csv_number(m.actor.actor_loss),
                              csv_number(m.actor.loss_r), csv_number(m.actor.loss_c),
                              csv_number(m.actor.logp_c_mean), csv_number(m.actor.entropy_d_mean),
                              csv_number(m.actor.std_mean), pid ? csv_number(m.lambda) : "nan",
                              pid ? csv_number(m.jc) : "nan"});
    const double remaining = static_cast<double>(config_.train.total_steps - step);
    const double eta_min = sps > 0 ? remaining / sps / 60.0 : 0.0;
    log_->info("step {}/{} ({:.1f}%) | SPS {:.0f} | ETA {:.1f} min | return(20) {:.1f} | cost(20) {:.1f} | "
               "collisions(20) {:.0f}% | qf1 {:.3g} | lambda {:.4g}",
               step, config_.train.total_steps, 100.0 * static_cast<double>(step) / static_cast<double>(config_.train.total_steps),
               sps, eta_min, ret, cost, 100.0 * collisions, m.critic.qf1_loss, pid ? m.lambda : 0.0);
  }

  // Serialises the agent (training pauses for this alone) and hands the files to the background writer.
  void save_checkpoint(bool periodic) {
    // The previous write must be done before its storage is reused (it usually is, long since).
    const double waited_s = seconds_waiting([&] { writer_->wait_idle(); });
    std::string storage = writer_->take_spare();
    const auto start = Clock::now();
    std::vector<CheckpointFile> files;
    {
      std::lock_guard agent_lock(agent_mu_);
      drain_pending();
      files.push_back({(run_dir_ / kLatestCheckpoint).string(),
                       agent_->checkpoint_payload(config_.train.checkpoint_buffer, std::move(storage))});
      if (periodic) {
        char name[64];
        std::snprintf(name, sizeof(name), "checkpoints/step_%09llu.ckpt", static_cast<unsigned long long>(env_steps_));
        files.push_back({(run_dir_ / name).string(), agent_->checkpoint_payload(false)});
      }
    }
    const double serialise_s = seconds_since(start);
    const std::size_t bytes = files.front().payload.size();
    writer_->submit(std::move(files));
    const double pause_s = serialise_s + waited_s;
    longest_checkpoint_pause_s_ = std::max(longest_checkpoint_pause_s_, pause_s);
    last_checkpoint_step_ = env_steps_;
    ++checkpoints_;
    log_->info("checkpoint at env step {}: training paused {:.0f} ms (serialised {:.1f} MB in {:.0f} ms, waited {:.0f} ms "
               "for the previous write)", static_cast<std::uint64_t>(env_steps_), 1e3 * pause_s, static_cast<double>(bytes) / 1e6,
               1e3 * serialise_s, 1e3 * waited_s);
  }

  // Runs on the writer's thread when a checkpoint's files are on disk.
  void checkpoint_written(const CheckpointWriteResult& r) {
    if (!r.error.empty()) {
      log_->error("checkpoint write failed: {} (the previous checkpoint is intact)", r.error);
      return;
    }
    std::string names;
    for (const auto& p : r.paths) names += (names.empty() ? "" : ", ") + fs::path(p).lexically_relative(run_dir_).string();
    log_->info("checkpoint written in the background: {} ({:.1f} MB in {:.2f} s, fsync'ed)", names, static_cast<double>(r.bytes) / 1e6, r.write_s);
  }

  // Removes files a killed run left half-written (never read: resume reads latest.ckpt only).
  void remove_partial_checkpoints() {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(run_dir_ / "checkpoints", ec)) {
      if (entry.path().extension() != ".tmp") continue;
      log_->warn("removing {}: a checkpoint write that did not finish", entry.path().string());
      fs::remove(entry.path(), ec);
    }
  }

  void finish(int status) {
    try {
      if (last_checkpoint_step_ != env_steps_) save_checkpoint(false);
      writer_->wait_idle();
      std::lock_guard agent_lock(agent_mu_);
      agent_->export_policy((run_dir_ / kPolicyFile).string());
      log_->info("exported policy -> {}", (run_dir_ / kPolicyFile).string());
    } catch (const std::exception& e) {
      log_->error("could not save the final checkpoint: {}", e.what());
    }
    for (auto& w : workers_)
      if (w.link.up()) w.link.client().close();
    log_->info("checkpoints: {} saved, longest training pause {:.0f} ms; bridge failures: {}, episodes interrupted: {}",
               checkpoints_, 1e3 * longest_checkpoint_pause_s_, bridge_failures_, episodes_interrupted_);
    const double wall = seconds_since(start_time_);
    log_->info("{} after {} env steps, {} gradient steps, {} episodes, {:.1f} min{}",
               status == 0 ? "done" : (status == 130 ? "interrupted" : "failed"),
               static_cast<std::uint64_t>(env_steps_), grad_steps_, episodes_finished_, wall / 60.0,
               status == 130 ? "; continue with --resume " + run_dir_.string() : "");
  }

  TrainConfig config_;
  TrainOptions options_;
  fs::path run_dir_;
  std::shared_ptr<spdlog::logger> log_;
  std::unique_ptr<CsvTable> episodes_csv_, progress_csv_;
  EnvSpec spec_;
  std::vector<Worker> workers_;
  std::size_t rr_ = 0;                      // next worker in turn
  std::uint64_t bridge_failures_ = 0;       // bridge failures seen
  std::uint64_t episodes_interrupted_ = 0;  // episodes cut short by a failure
  std::unique_ptr<CheckpointWriter> writer_;  // writes checkpoint files in the background
  double longest_checkpoint_pause_s_ = 0.0;   // longest pause of training for a checkpoint, s
  int checkpoints_ = 0;                       // checkpoints saved
  std::uint64_t last_checkpoint_step_ = ~0ULL;  // env step of the latest checkpoint
  std::unique_ptr<agent::PasacAgent> agent_;
  agent::Policy acting_policy_;   // actor copy this thread acts with (overlap)
  agent::Rng act_rng_{0};         // action noise of acting_policy_ (overlap)
  PolicyDriver driver_;           // the config's shields and actuator lag
  CostRules cost_rules_;          // the training cost (with the bridge's TTC threshold)
  std::unique_ptr<LearnerActor> learner_actor_;  // acts with agent_ (single-threaded)
  std::unique_ptr<PolicyActor> policy_actor_;    // acts with acting_policy_ and act_rng_ (overlap)
  std::uint64_t next_episode_ = 0;
  std::atomic<std::uint64_t> env_steps_{0};
  std::uint64_t grad_steps_ = 0;  // guarded by progress_mu_ when the learner runs
  std::uint64_t episodes_finished_ = 0;
  agent::UpdateMetrics last_metrics_;
  RecentEpisodes recent_;
  Clock::time_point start_time_, last_log_time_;
  std::int64_t last_log_step_ = 0;

  std::mutex agent_mu_;    // the agent (update, observe, save)
  std::mutex queue_mu_;    // pending_
  std::mutex policy_mu_;   // acting_policy_
  std::mutex progress_mu_; // grad_steps_, last_metrics_, learner flags
  std::condition_variable progress_cv_;
  std::deque<PendingTransition> pending_;
  std::thread learner_;
  bool learner_quit_ = false;
  bool learner_failed_ = false;
  std::string learner_error_;
};

}  // namespace

int train(const TrainConfig& config, const TrainOptions& options) {
  Trainer trainer(config, options);
  return trainer.run();
}

}  // namespace lc::app
