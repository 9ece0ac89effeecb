#include "watcher.hpp"

#include <chrono>
#include <thread>

#include <spdlog/spdlog.h>

#include "run/bridge_link.hpp"
#include "driving/driver.hpp"
#include "driving/reset_params.hpp"
#include "pasac_agent.hpp"
#include "run/stop_signal.hpp"
#include "run/train_config.hpp"
#include "trainer.hpp"

namespace lc::app {
namespace {

namespace fs = std::filesystem;

// Preference on equal modification times: lower is cheaper to read (same actor).
int tie_rank(const fs::path& p) {
  if (p.filename() == kPolicyFile) return 0;
  if (p.filename() == "latest.ckpt") return 2;
  return 1;
}

// Considers one candidate file (missing files are skipped: a run may rename them meanwhile).
void consider(const fs::path& p, bool checkpoint, std::optional<PolicySource>& best) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return;
  const auto mtime = fs::last_write_time(p, ec);
  if (ec) return;
  if (!best || mtime > best->mtime || (mtime == best->mtime && tie_rank(p) < tie_rank(best->path)))
    best = PolicySource{p, mtime, checkpoint};
}

// "path (env step N)" or "path" for a policy file.
std::string describe(const PolicySource& s, std::int64_t env_steps) {
  return env_steps >= 0 ? s.path.string() + " (env step " + std::to_string(env_steps) + ")" : s.path.string();
}

// Sleeps up to seconds, returning early on a stop request.
void sleep_unless_stopped(double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!stop_requested() && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

class Watcher {
 public:
  explicit Watcher(const WatchOptions& options) : options_(options) {
    const fs::path config = fs::path(options.run_dir) / "config.toml";
    config_ = fs::exists(config) ? load_config(config.string(), {}) : default_config("pasac_pidlag");
    if (options_.time_limit_s > 0.0) config_.env.time_limit_s = options_.time_limit_s;
  }

  int run() {
    if (!fs::is_directory(options_.run_dir))
      throw std::invalid_argument("run folder " + options_.run_dir + " does not exist (give runs/<name> of a training run)");
    BridgeLink link(options_.bridge, "agent-watch", config_.connection);
    link.connect_now();
    spdlog::info("watching {} on bridge {}: density {} veh/km, time limit {} s, first seed {}", options_.run_dir,
                 link.address(), options_.density_veh_per_km, config_.env.time_limit_s, options_.seed);
    std::uint64_t seed = options_.seed;
    while (!stop_requested()) {
      if (!refresh_policy()) {
        sleep_unless_stopped(options_.poll_s);
        continue;
      }
      run_episode(link, seed++);
    }
    if (link.up()) link.client().close();
    spdlog::info("stopped after {} episodes, {} policy loads", episodes_, loads_);
    return 130;
  }

 private:
  // Loads the run's newest policy when it is newer than the one in use; false while there is none at all.
  bool refresh_policy() {
    const auto newest = newest_policy_source(options_.run_dir);
    if (!newest) {
      if (!waiting_logged_) spdlog::info("waiting for {} to save a policy or checkpoint", options_.run_dir);
      waiting_logged_ = true;
      return policy_.has_value();
    }
    const bool same_as_loaded = loaded_ && newest->path == loaded_->path && newest->mtime == loaded_->mtime;
    const bool refused_before = refused_ && newest->path == refused_->path && newest->mtime == refused_->mtime;
    if (same_as_loaded || refused_before || (loaded_ && newest->mtime < loaded_->mtime)) return policy_.has_value();
    try {
      std::int64_t env_steps = -1;
      agent::Policy policy = load_policy_source(*newest, env_steps);
      if (policy_)
        spdlog::info("loaded a newer policy from {}", describe(*newest, env_steps));
      else
        spdlog::info("loaded policy from {}", describe(*newest, env_steps));
      policy_.emplace(std::move(policy));
      loaded_ = newest;
      ++loads_;
    } catch (const std::exception& e) {
      spdlog::warn("cannot load {}: {}; {}", newest->path.string(), e.what(),
                   policy_ ? "keeping the policy in use" : "waiting for the next one");
      refused_ = newest;
    }
    return policy_.has_value();
  }

  // One episode with the current policy; a bridge failure ends it early (the link reconnects next time).
  void run_episode(BridgeLink& link, std::uint64_t seed) {
    const ResetParams params = policy_reset_params(config_, seed, options_.density_veh_per_km, &*policy_);
    agent::Rng unused_rng(0);  // deterministic acting draws nothing
    PolicyActor actor(*policy_, ActMode::kDeterministic, unused_rng);
    const PolicyDriver driver(own_shields(*policy_), params.accel_lag_alpha);  // the shields of its training
    try {
      std::optional<StepResult> first;
      if (link.up()) {
        first = link.client().reset(params);
      } else {
        first = link.revive_blocking(params, [] { return stop_requested(); });
        if (!first) return;
        spdlog::info("bridge {} serving again after {:.1f} s down", link.address(), link.last_outage_s());
      }
      StepResult obs = *first;
      double ret = 0.0, cost = 0.0;
      int steps = 0, lane_changes = 0;
      InterventionCounts counted;  // what the shields and SUMO did in the episode
      while (!stop_requested()) {
        const DrivenAction driven = driver.choose(obs, actor);
        const StepResult r = link.client().step(driven.sent);
        counted.add(step_interventions(&driven, r));
        ret += r.reward;
        cost += r.cost;
        ++steps;
        lane_changes += r.lane_change_executed ? 1 : 0;
        if (r.terminated || r.truncated) {
          ++episodes_;
          spdlog::info("episode {} (seed {}): {} steps, return {:.2f}, cost {:.0f}, {}, {} lane changes ({} refused, "
                       "{} masked), shield capped {} steps (mean cut {:.2f} m/s^2)", episodes_, seed, steps, ret, cost,
                       r.collided ? "collision" : "no collision", lane_changes, counted.lane_changes_refused,
                       counted.lane_changes_masked, counted.shield_capped_steps, counted.shield_cut_mean_mps2());
          return;
        }
        obs = r;
      }
    } catch (const EnvError& e) {
      if (!is_bridge_failure(e)) throw;
      spdlog::warn("bridge {} failed (seed {}): {}; reconnecting", link.address(), seed, e.what());
      link.fail(e.what());
    }
  }

  WatchOptions options_;
  TrainConfig config_;                   // the run's config (env settings, connection settings)
  std::optional<agent::Policy> policy_;  // the policy in use
  std::optional<PolicySource> loaded_;   // where it came from
  std::optional<PolicySource> refused_;  // the last source that could not be read (not tried again)
  bool waiting_logged_ = false;          // "waiting" was logged once
  int episodes_ = 0;                     // finished episodes
  int loads_ = 0;                        // policies loaded
};

}  // namespace

std::optional<PolicySource> newest_policy_source(const fs::path& run_dir) {
  std::optional<PolicySource> best;
  consider(run_dir / kPolicyFile, false, best);
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(run_dir / "checkpoints", ec)) {
    const fs::path& p = entry.path();
    const std::string name = p.filename().string();
    if (p.extension() != ".ckpt") continue;  // .tmp: a write in progress
    if (name == "latest.ckpt" || name.rfind("step_", 0) == 0) consider(p, true, best);
  }
  return best;
}

agent::Policy load_policy_source(const PolicySource& source, std::int64_t& env_steps) {
  env_steps = -1;
  if (!source.checkpoint) return agent::Policy::load(source.path.string());
  const auto agent = agent::PasacAgent::load_checkpoint(source.path.string());
  env_steps = static_cast<std::int64_t>(agent->env_steps());
  return agent->make_policy();
}

int watch(const WatchOptions& options) {
  install_stop_signals();
  Watcher watcher(options);
  return watcher.run();
}

}  // namespace lc::app
