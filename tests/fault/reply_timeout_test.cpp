// The client's per-request reply timeouts against a bridge that accepts and never answers (a hung bridge:
// the kernel completes the connection, nothing reads it): a step gives up after the step timeout, a reset
// after the reset timeout, and the error names the request, the time and the setting.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <string>

#include "env_client.hpp"

namespace lc::test {
namespace {

using Clock = std::chrono::steady_clock;

// A listening socket on 127.0.0.1 that never accepts or answers.
class SilentListener {
 public:
  SilentListener() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = 0;
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    EXPECT_EQ(::listen(fd_, 8), 0);
    socklen_t len = sizeof addr;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
  }
  ~SilentListener() { ::close(fd_); }
  SilentListener(const SilentListener&) = delete;
  SilentListener& operator=(const SilentListener&) = delete;
  int port() const { return port_; }

 private:
  int fd_ = -1;    // the listening socket
  int port_ = 0;   // its port
};

// Runs f, which must throw EnvError "connection"; returns the seconds it took and the message.
template <class F>
std::pair<double, std::string> timed_failure(F&& f) {
  const auto start = Clock::now();
  try {
    f();
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "connection") << e.what();
    return {std::chrono::duration<double>(Clock::now() - start).count(), e.what()};
  }
  ADD_FAILURE() << "no timeout";
  return {0.0, ""};
}

TEST(ReplyTimeouts, AStepWaitsTheStepTimeoutAndAResetTheResetTimeout) {
  SilentListener bridge;
  EnvClient client;
  client.set_reply_timeout_s(0.3, "connection.step_timeout_s");
  client.set_reset_timeout_s(1.2, "connection.reset_timeout_s");
  client.connect("127.0.0.1", bridge.port());
  const auto [step_s, step_message] = timed_failure([&] { client.step(Action{}); });
  EXPECT_GE(step_s, 0.29);
  EXPECT_LT(step_s, 1.0) << "the step waited the reset timeout";
  EXPECT_NE(step_message.find("no reply to the step request within 0.3 s (connection.step_timeout_s)"),
            std::string::npos)
      << step_message;
  EXPECT_FALSE(client.connected()) << "a timed-out client is disconnected";

  client.connect("127.0.0.1", bridge.port());
  const auto [reset_s, reset_message] = timed_failure([&] { client.reset(ResetParams{}); });
  EXPECT_GE(reset_s, 1.19);
  EXPECT_LT(reset_s, 3.0);
  EXPECT_NE(reset_message.find("no reply to the reset request within 1.2 s (connection.reset_timeout_s)"),
            std::string::npos)
      << reset_message;
}

TEST(ReplyTimeouts, APerCallTimeoutOverridesTheClientsOwn) {
  SilentListener bridge;
  EnvClient client;
  client.set_reply_timeout_s(30.0);
  client.connect("127.0.0.1", bridge.port());
  const auto [step_s, step_message] = timed_failure([&] { client.step(Action{}, 0.2); });
  EXPECT_LT(step_s, 2.0);
  EXPECT_NE(step_message.find("no reply to the step request within 0.2 s"), std::string::npos) << step_message;
  client.connect("127.0.0.1", bridge.port());
  const auto [reset_s, reset_message] = timed_failure([&] { client.reset(ResetParams{}, 0.2); });
  EXPECT_LT(reset_s, 2.0);
  EXPECT_NE(reset_message.find("no reply to the reset request within 0.2 s"), std::string::npos) << reset_message;
}

TEST(ReplyTimeouts, WithoutAResetTimeoutAResetWaitsTheReplyTimeout) {
  SilentListener bridge;
  EnvClient client;
  client.set_reply_timeout_s(0.3);
  client.connect("127.0.0.1", bridge.port());
  const auto [reset_s, reset_message] = timed_failure([&] { client.reset(ResetParams{}); });
  EXPECT_LT(reset_s, 2.0);
  EXPECT_NE(reset_message.find("within 0.3 s (reply_timeout_s)"), std::string::npos) << reset_message;
  EXPECT_THROW(client.set_reset_timeout_s(-1.0), std::invalid_argument);
  EXPECT_THROW(client.step(Action{}, std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace lc::test
