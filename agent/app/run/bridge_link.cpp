#include "bridge_link.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <thread>

namespace lc::app {

bool is_bridge_failure(const EnvError& e) {
  return e.code == "connection" || e.code == "sumo_error" || e.code == "bad_reply" || e.code == "busy";
}

namespace {

// Gives the client the reply timeouts of the settings: steps and handshakes, resets (each named by the key
// that sets it, for the timeout's message).
void set_timeouts(EnvClient& client, const ConnectionSettings& s) {
  client.set_reply_timeout_s(s.step_wait_s(), s.step_timeout_s < s.reply_timeout_s ? "connection.step_timeout_s"
                                                                                   : "connection.reply_timeout_s");
  client.set_reset_timeout_s(s.reset_wait_s(), s.reset_timeout_s < s.reply_timeout_s ? "connection.reset_timeout_s"
                                                                                      : "connection.reply_timeout_s");
}

}  // namespace

struct BridgeLink::Attempt {
  std::unique_ptr<EnvClient> client;  // connected, handshaken and reset (when error is empty)
  StepResult obs;                     // the reset's observation
  std::optional<EnvError> error;      // what failed
};

BridgeLink::BridgeLink(BridgeAddress where, std::string client_name, ConnectionSettings settings)
    : where_(std::move(where)),
      address_(where_.host + ":" + std::to_string(where_.port)),
      client_name_(std::move(client_name)),
      settings_(settings),
      retry_wait_s_(settings.retry_initial_s) {}

BridgeLink::~BridgeLink() {
  if (attempt_.valid()) attempt_.wait();
}
BridgeLink::BridgeLink(BridgeLink&&) noexcept = default;
BridgeLink& BridgeLink::operator=(BridgeLink&&) noexcept = default;

EnvSpec BridgeLink::connect_now() {
  client_ = std::make_unique<EnvClient>();
  set_timeouts(*client_, settings_);
  try {
    client_->connect(where_.host, where_.port);
  } catch (const EnvError& e) {
    throw EnvError(e.code, std::string(e.what()) + " (is a bridge running there? start one with launch_scripts/start_bridge.sh, "
                                                   "or let launch_scripts/train.sh start the stack)");
  }
  const EnvSpec spec = client_->hello(client_name_);
  up_ = true;
  return spec;
}

void BridgeLink::fail(const std::string& what) {
  if (client_) client_->disconnect();
  last_error_ = what;
  if (!up_) return;
  up_ = false;
  down_since_ = Clock::now();
  retry_wait_s_ = settings_.retry_initial_s;
  next_attempt_ = down_since_ + std::chrono::milliseconds(static_cast<long long>(settings_.retry_initial_s * 1000));
}

double BridgeLink::down_s() const {
  return up_ ? 0.0 : std::chrono::duration<double>(Clock::now() - down_since_).count();
}

std::optional<StepResult> BridgeLink::poll_revive(const ResetParams& params) {
  if (up_) return std::nullopt;
  if (attempt_.valid()) {
    if (attempt_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return std::nullopt;
    const std::shared_ptr<Attempt> a = attempt_.get();
    if (!a->error) {
      last_outage_s_ = down_s();
      client_ = std::move(a->client);
      up_ = true;
      ++reconnections_;
      return a->obs;
    }
    if (!is_bridge_failure(*a->error)) throw *a->error;
    last_error_ = a->error->what();
    next_attempt_ = Clock::now() + std::chrono::milliseconds(static_cast<long long>(retry_wait_s_ * 1000));
    retry_wait_s_ = std::min(2.0 * retry_wait_s_, settings_.retry_max_s);
  }
  if (down_s() > settings_.unreachable_limit_s) {
    char msg[160];
    std::snprintf(msg, sizeof(msg), "bridge %s has not served for %.0f s (connection.unreachable_limit_s = %g)",
                  address_.c_str(), down_s(), settings_.unreachable_limit_s);
    throw BridgeUnreachable(std::string(msg) + "; last error: " + last_error_);
  }
  if (Clock::now() < next_attempt_) return std::nullopt;
  const BridgeAddress where = where_;
  const std::string name = client_name_;
  const ConnectionSettings settings = settings_;
  attempt_ = std::async(std::launch::async, [where, name, settings, params] {
    auto a = std::make_shared<Attempt>();
    try {
      auto client = std::make_unique<EnvClient>();
      set_timeouts(*client, settings);
      client->connect(where.host, where.port);
      client->hello(name);
      a->obs = client->reset(params);
      a->client = std::move(client);
    } catch (const EnvError& e) {
      a->error = e;
    } catch (const std::exception& e) {
      a->error = EnvError("connection", e.what());
    }
    return a;
  });
  return std::nullopt;
}

std::optional<StepResult> BridgeLink::revive_blocking(const ResetParams& params, const std::function<bool()>& stop) {
  while (!stop()) {
    if (auto obs = poll_revive(params)) return obs;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return std::nullopt;
}

}  // namespace lc::app
