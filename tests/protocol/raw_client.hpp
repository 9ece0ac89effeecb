// A raw TCP client for protocol tests: sends arbitrary bytes and reads frames, with timeouts.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "frame.hpp"

namespace lc::test {

class RawClient {
 public:
  // Connects to 127.0.0.1:port; throws if it cannot.
  explicit RawClient(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
      ::close(fd_);
      throw std::runtime_error("RawClient: cannot connect to port " + std::to_string(port));
    }
    int one = 1;
    ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  }
  ~RawClient() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawClient(const RawClient&) = delete;
  RawClient& operator=(const RawClient&) = delete;

  // Sends bytes as they are.
  void send_bytes(const std::string& bytes) {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) throw std::runtime_error("RawClient: send failed");
      sent += static_cast<std::size_t>(n);
    }
  }
  // Sends one well-formed frame around payload.
  void send_frame(const std::string& payload) {
    std::string frame;
    append_frame(frame, payload);
    send_bytes(frame);
  }
  // Reads one frame's payload; nullopt if the connection closed or timeout_s passed first.
  std::optional<std::string> read_frame(double timeout_s = 5.0) {
    std::string header;
    if (!read_exact(header, kFrameHeaderBytes, timeout_s)) return std::nullopt;
    const auto n = decode_frame_header(reinterpret_cast<const std::uint8_t*>(header.data()));
    std::string payload;
    if (!read_exact(payload, n, timeout_s)) return std::nullopt;
    return payload;
  }
  // True when the peer closes the connection within timeout_s (data still arriving is discarded).
  bool closed_by_peer(double timeout_s = 5.0) {
    char buffer[4096];
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const ssize_t n = ::recv(fd_, buffer, sizeof(buffer), 0);
      if (n <= 0) return true;
    }
    return false;
  }
  // Closes the socket now.
  void close_now() {
    ::close(fd_);
    fd_ = -1;
  }

 private:
  bool read_exact(std::string& out, std::size_t n, double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    out.resize(n);
    std::size_t got = 0;
    while (got < n) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0) return false;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left.count())) <= 0) return false;
      const ssize_t r = ::recv(fd_, out.data() + got, n - got, 0);
      if (r <= 0) return false;
      got += static_cast<std::size_t>(r);
    }
    return true;
  }
  int fd_ = -1;  // the socket
};

}  // namespace lc::test
