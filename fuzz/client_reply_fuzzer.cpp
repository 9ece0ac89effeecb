// libFuzzer target client_reply: what a bridge sends back, read by a real EnvClient over a loopback TCP
// connection. Input: byte 0 picks the call ('h' hello, 's' spec, 'r' reset, 't' step; other values by
// value mod 4), byte 1 'f' frames the rest with a correct length prefix, anything else sends the rest
// as raw bytes (length prefix included, so bad, short and oversized frames are tried too). The harness
// writes those bytes, ends its side of the connection, then makes the call. A call either returns a
// result that the tree decoder reads identically from a well-formed ok reply, or throws lc::EnvError
// with a PROTOCOL.md code (connection, bad_reply, or the bridge's code from an error reply). Anything
// else (a crash, UB, another exception, a hang) is a finding.
#include <arpa/inet.h>
#include <cerrno>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "env_client.hpp"
#include "frame.hpp"
#include "fuzz_check.hpp"
#include "json_codec.hpp"
#include "step_result_compare.hpp"

namespace {

using nlohmann::json;
using namespace lc;
using lc::fuzz::require;

// Largest reply the harness writes before the client reads (stays within the loopback buffers), bytes.
constexpr std::size_t kMaxReplyBytes = 32 * 1024;

// The loopback listening socket, opened once per process.
struct Listener {
  int fd = -1;    // listening socket
  int port = 0;   // its port on 127.0.0.1
  Listener() {
    fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    require(fd >= 0 && ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0 && ::listen(fd, 16) == 0,
            "cannot listen on 127.0.0.1");
    socklen_t len = sizeof(addr);
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
    port = ntohs(addr.sin_port);
  }
};

enum class Call { kHello, kSpec, kReset, kStep };

Call pick_call(std::uint8_t b) {
  switch (b) {
    case 'h': return Call::kHello;
    case 's': return Call::kSpec;
    case 'r': return Call::kReset;
    case 't': return Call::kStep;
    default: return static_cast<Call>(b % 4);
  }
}

// The harness's own socket calls retry on EINTR (see restart_after_timer_signal).
void write_all(int fd, const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    require(n > 0, "writing the reply to the client failed");
    done += static_cast<std::size_t>(n);
  }
}

int accept_client(int listen_fd) {
  for (;;) {
    const int fd = ::accept(listen_fd, nullptr, nullptr);
    if (fd >= 0 || errno != EINTR) return fd;
  }
}

// Connects the client to the harness's listener (not under test: a failure is the harness's).
void connect_client(EnvClient& client, int port) {
  try {
    client.connect("127.0.0.1", port);
  } catch (const EnvError& e) {
    fuzz::fail(std::string("cannot connect to the harness's listener: ") + e.what());
  }
}

// The first frame's payload in wire, if the bytes hold a whole valid frame.
bool first_payload(const std::string& wire, std::string& payload) {
  if (wire.size() < kFrameHeaderBytes) return false;
  const CheckedFrameHeader header = check_frame_header(reinterpret_cast<const std::uint8_t*>(wire.data()));
  if (header.error_code || wire.size() - kFrameHeaderBytes < header.payload_bytes) return false;
  payload = wire.substr(kFrameHeaderBytes, header.payload_bytes);
  return true;
}

// A call that returned: the reply was a whole frame holding a well-formed ok reply of that call.
json require_ok_reply(const std::string& wire) {
  std::string payload;
  require(first_payload(wire, payload), "a call returned without a whole valid reply frame");
  const json tree = json::parse(payload, nullptr, false);
  require(!tree.is_discarded() && tree.is_object(), "a call returned on a reply that is not a JSON object: " + payload);
  require(tree.value("status", json()) == "ok", "a call returned on a reply whose status is not ok: " + payload);
  return tree;
}

void check_step_result(const std::string& wire, const StepResult& returned) {
  const json tree = require_ok_reply(wire);
  StepResult reference;
  try {
    reference = step_result_from_json(tree);
  } catch (const EnvError& e) {
    fuzz::fail("EnvClient accepted a step reply the tree decoder rejects (" + std::string(e.what()) + "): " +
               tree.dump());
  }
  const std::string diff = fuzz::first_difference(returned, reference);
  require(diff.empty(), "EnvClient and the tree decoder disagree on " + diff + ": " + tree.dump());
  const json& info = tree.at("info");
  require(info.at("ego_lane") == returned.ego_lane && info.at("episode_step") == returned.episode_step &&
              info.at("lane_change_commanded") == returned.lane_change_commanded,
          "an integer field was read as another value: " + info.dump());
}

void check_spec(const std::string& wire) {
  const json tree = require_ok_reply(wire);
  require(tree.contains("spec"), "EnvClient accepted a reply without spec");
  try {
    env_spec_from_json(tree["spec"]);
  } catch (const EnvError& e) {
    fuzz::fail("EnvClient accepted a spec the tree decoder rejects: " + std::string(e.what()));
  }
}

// An error from a call: a client code, or a bridge code; a code outside PROTOCOL.md only when the reply
// itself is an error reply carrying that code.
void check_error(const std::string& wire, const EnvError& e, const EnvClient& client) {
  if (e.code == "connection") require(!client.connected(), "connection error but the client stays connected");
  if (e.code == "connection" || e.code == "bad_reply" || fuzz::is_bridge_code(e.code)) return;
  std::string payload;
  require(first_payload(wire, payload), "code " + e.code + " without a whole reply frame");
  const json tree = json::parse(payload, nullptr, false);
  require(!tree.is_discarded() && tree.is_object() && tree.value("status", json()) == "error" &&
              tree.value("code", json()) == e.code,
          "EnvError code \"" + e.code + "\" (" + e.what() + ") is not in PROTOCOL.md nor the reply's code: " +
              payload);
}

// libFuzzer's -timeout timer is a SIGALRM handler installed without SA_RESTART: it would make the
// client's blocking socket calls fail with EINTR at random. With SA_RESTART they resume, and the handler
// still reports a hung input.
bool restart_after_timer_signal() {
  struct sigaction action {};
  if (sigaction(SIGALRM, nullptr, &action) != 0) return false;
  action.sa_flags |= SA_RESTART;
  return sigaction(SIGALRM, &action, nullptr) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool timer_restarts = restart_after_timer_signal();
  require(timer_restarts, "cannot set SA_RESTART on libFuzzer's SIGALRM handler");
  static Listener listener;
  static EnvClient client;
  if (size < 2 || size > kMaxReplyBytes) return -1;  // not kept in the corpus
  const Call call = pick_call(data[0]);
  const std::string rest(reinterpret_cast<const char*>(data + 2), size - 2);
  std::string wire;
  if (data[1] == 'f') {
    if (rest.empty()) return -1;
    append_frame(wire, rest);
  } else {
    wire = rest;
  }

  connect_client(client, listener.port);  // completes in the backlog before accept
  const int served = accept_client(listener.fd);
  require(served >= 0, "accept failed");
  const linger abort_on_close{1, 0};  // close with a reset: no TIME_WAIT pile-up over millions of inputs
  ::setsockopt(served, SOL_SOCKET, SO_LINGER, &abort_on_close, sizeof(abort_on_close));
  write_all(served, wire);
  ::shutdown(served, SHUT_WR);  // a short reply ends in EOF, never in a wait
  try {
    switch (call) {
      case Call::kHello: client.hello("fuzz"); check_spec(wire); break;
      case Call::kSpec: client.spec(); check_spec(wire); break;
      case Call::kReset: check_step_result(wire, client.reset(ResetParams{})); break;
      case Call::kStep: check_step_result(wire, client.step(Action{0.5, 0})); break;
    }
  } catch (const EnvError& e) {
    check_error(wire, e, client);
  } catch (const std::exception& e) {
    fuzz::fail(std::string("EnvClient threw a non-EnvError exception: ") + e.what());
  }
  ::close(served);
  return 0;
}
