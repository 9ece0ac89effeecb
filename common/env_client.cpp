#include "env_client.hpp"

#include <utility>  // before Asio: Boost 1.74 with C++20 needs std::exchange declared

#include <boost/asio.hpp>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <poll.h>

#include "frame.hpp"
#include "json_codec.hpp"
#include "step_reply_text.hpp"

namespace lc {

namespace asio = boost::asio;
using asio::ip::tcp;

namespace {

// How long a call waits for its reply and which setting said so (for the error message).
struct ReplyTimeout {
  double seconds = 0.0;  // longest wait, s (0: forever)
  std::string source;    // the setting it came from ("" for a per-call timeout)
};

ReplyTimeout checked_timeout(double timeout_s, std::string source) {
  if (!std::isfinite(timeout_s) || timeout_s < 0)
    throw std::invalid_argument("reply timeout must be a finite number >= 0 s" +
                                (source.empty() ? std::string() : " (" + source + ")"));
  return ReplyTimeout{timeout_s, std::move(source)};
}

}  // namespace

struct EnvClient::Impl {
  asio::io_context io;        // owns the socket's reactor
  tcp::socket socket{io};     // connection to the bridge
  std::string address;        // "host:port"
  std::string out_frame;      // reused buffer of the outgoing frame (header + payload)
  std::string in_payload;     // reused buffer of the incoming payload
  ReplyTimeout reply_timeout{0.0, "reply_timeout_s"};  // every request but reset (0 s: forever)
  std::optional<ReplyTimeout> reset_timeout;           // resets (none: reply_timeout)

  [[noreturn]] void connection_lost(const std::string& what) {
    boost::system::error_code ignored;
    socket.close(ignored);
    throw EnvError("connection", "bridge at " + address + ": " + what);
  }

  // Sends out_frame's payload text (already in out_frame after the 4 reserved header bytes).
  void send_prepared() {
    const std::size_t payload_bytes = out_frame.size() - kFrameHeaderBytes;
    if (payload_bytes > kMaxFramePayloadBytes) throw EnvError("bad_request", "request exceeds the 1 MiB frame limit");
    const auto header = encode_frame_header(static_cast<std::uint32_t>(payload_bytes));
    std::memcpy(out_frame.data(), header.data(), kFrameHeaderBytes);
    if (!socket.is_open()) throw EnvError("connection", "not connected to a bridge (call connect first)");
    boost::system::error_code ec;
    asio::write(socket, asio::buffer(out_frame), ec);
    if (ec) connection_lost("sending a request failed: " + ec.message());
  }

  // Reads exactly n bytes into data before the deadline (timeout.seconds after the reply was awaited).
  void read_exact(void* data, std::size_t n, std::chrono::steady_clock::time_point deadline, const char* what,
                  const ReplyTimeout& timeout, const char* request_type) {
    auto* p = static_cast<char*>(data);
    std::size_t got = 0;
    while (got < n) {
      if (timeout.seconds > 0) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
        pollfd pfd{socket.native_handle(), POLLIN, 0};
        const int ready = left.count() > 0 ? ::poll(&pfd, 1, static_cast<int>(left.count())) : 0;
        if (ready == 0) {
          char msg[160];
          std::snprintf(msg, sizeof(msg), "no reply to the %s request within %g s%s%s%s", request_type, timeout.seconds,
                        timeout.source.empty() ? "" : " (", timeout.source.c_str(), timeout.source.empty() ? "" : ")");
          connection_lost(msg);
        }
        if (ready < 0 && errno != EINTR) connection_lost(std::string("waiting for a reply failed: ") + std::strerror(errno));
        if (ready < 0) continue;
      }
      boost::system::error_code ec;
      const std::size_t k = socket.read_some(asio::buffer(p + got, n - got), ec);
      if (ec)
        connection_lost(ec == asio::error::eof ? std::string("the bridge closed the connection") +
                                                     (got > 0 || std::strcmp(what, "header") != 0 ? " in the middle of a reply" : "")
                                               : std::string("reading a reply (") + what + ") failed: " + ec.message());
      got += k;
    }
  }

  // Reads one reply frame into in_payload, waiting up to timeout for it.
  void receive_payload(const ReplyTimeout& timeout, const char* request_type) {
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::milliseconds(static_cast<long long>(std::ceil(timeout.seconds * 1000.0)));
    std::uint8_t header[kFrameHeaderBytes];
    read_exact(header, sizeof header, deadline, "header", timeout, request_type);
    const std::uint32_t n = decode_frame_header(header);
    if (const auto err = frame_length_error(n))
      connection_lost("reply frame has invalid length " + std::to_string(n) + " (" + *err + ")");
    in_payload.resize(n);
    read_exact(in_payload.data(), n, deadline, "payload", timeout, request_type);
  }

  // The timeout of a reset's reply.
  const ReplyTimeout& reset_reply_timeout() const { return reset_timeout ? *reset_timeout : reply_timeout; }

  // Parses in_payload; throws on an error reply.
  nlohmann::json parse_reply() {
    nlohmann::json reply = nlohmann::json::parse(in_payload, nullptr, false);
    if (reply.is_discarded() || !reply.is_object())
      throw EnvError("bad_reply", "bridge at " + address + " sent a reply that is not a JSON object");
    try {
      throw_if_error_reply(reply);
    } catch (const EnvError& e) {
      // The bridge closes the connection after these codes.
      if (e.code == "busy" || e.code == "version_mismatch" || e.code == "frame_too_large" ||
          e.code == "empty_frame") {
        boost::system::error_code ignored;
        socket.close(ignored);
      }
      throw;
    }
    return reply;
  }

  nlohmann::json request(const nlohmann::json& req, const char* request_type) {
    out_frame.assign(kFrameHeaderBytes, '\0');
    out_frame += dump_json(req);
    send_prepared();
    receive_payload(reply_timeout, request_type);
    return parse_reply();
  }

  // Reads a reset/step reply: one pass when it is an ok reply, the tree decoder (precise errors) if not.
  StepResult receive_step_result(const ReplyTimeout& timeout, const char* request_type) {
    receive_payload(timeout, request_type);
    StepResult result;
    if (try_read_step_reply(in_payload, result)) return result;
    return step_result_from_json(parse_reply());
  }
};

EnvClient::EnvClient() : impl_(std::make_unique<Impl>()) {
  std::signal(SIGPIPE, SIG_IGN);  // a dead bridge must give an error, not kill the process
}

EnvClient::~EnvClient() { close(); }

void EnvClient::connect(const std::string& host, int port) {
  close();
  impl_->address = host + ":" + std::to_string(port);
  boost::system::error_code ec;
  tcp::resolver resolver(impl_->io);
  const auto endpoints = resolver.resolve(host, std::to_string(port), ec);
  if (ec) throw EnvError("connection", "cannot resolve bridge host " + impl_->address + ": " + ec.message());
  asio::connect(impl_->socket, endpoints, ec);
  if (ec) {
    impl_->socket.close();
    throw EnvError("connection", "cannot connect to the bridge at " + impl_->address + ": " + ec.message());
  }
  impl_->socket.set_option(tcp::no_delay(true), ec);
}

EnvSpec EnvClient::hello(const std::string& client_name) {
  const auto reply = impl_->request(hello_request(client_name), "hello");
  const auto spec = reply.find("spec");
  if (spec == reply.end()) throw EnvError("bad_reply", "hello reply has no 'spec'");
  return env_spec_from_json(*spec);
}

EnvSpec EnvClient::spec() {
  const auto reply = impl_->request(nlohmann::json{{"type", "spec"}}, "spec");
  const auto spec = reply.find("spec");
  if (spec == reply.end()) throw EnvError("bad_reply", "spec reply has no 'spec'");
  return env_spec_from_json(*spec);
}

StepResult EnvClient::reset(const ResetParams& params) {
  impl_->out_frame.assign(kFrameHeaderBytes, '\0');
  impl_->out_frame += dump_json(reset_request(params));
  impl_->send_prepared();
  return impl_->receive_step_result(impl_->reset_reply_timeout(), "reset");
}

StepResult EnvClient::reset(const ResetParams& params, double timeout_s) {
  const ReplyTimeout timeout = checked_timeout(timeout_s, "");
  impl_->out_frame.assign(kFrameHeaderBytes, '\0');
  impl_->out_frame += dump_json(reset_request(params));
  impl_->send_prepared();
  return impl_->receive_step_result(timeout, "reset");
}

StepResult EnvClient::step(const Action& action) {
  impl_->out_frame.assign(kFrameHeaderBytes, '\0');
  write_step_request(impl_->out_frame, action);
  impl_->send_prepared();
  return impl_->receive_step_result(impl_->reply_timeout, "step");
}

StepResult EnvClient::step(const Action& action, double timeout_s) {
  const ReplyTimeout timeout = checked_timeout(timeout_s, "");
  impl_->out_frame.assign(kFrameHeaderBytes, '\0');
  write_step_request(impl_->out_frame, action);
  impl_->send_prepared();
  return impl_->receive_step_result(timeout, "step");
}

void EnvClient::close() {
  if (!impl_ || !impl_->socket.is_open()) return;
  try {
    impl_->request(nlohmann::json{{"type", "close"}}, "close");
  } catch (const std::exception&) {
    // closing anyway
  }
  boost::system::error_code ignored;
  impl_->socket.shutdown(tcp::socket::shutdown_both, ignored);
  impl_->socket.close(ignored);
}

void EnvClient::disconnect() {
  if (!impl_ || !impl_->socket.is_open()) return;
  boost::system::error_code ignored;
  impl_->socket.shutdown(tcp::socket::shutdown_both, ignored);
  impl_->socket.close(ignored);
}

void EnvClient::set_reply_timeout_s(double timeout_s, const std::string& source) {
  impl_->reply_timeout = checked_timeout(timeout_s, source);
}

void EnvClient::set_reset_timeout_s(double timeout_s, const std::string& source) {
  impl_->reset_timeout = checked_timeout(timeout_s, source);
}

bool EnvClient::connected() const { return impl_->socket.is_open(); }

const std::string& EnvClient::address() const { return impl_->address; }

}  // namespace lc
