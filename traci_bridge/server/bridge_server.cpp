#include "bridge_server.hpp"

#include <spdlog/spdlog.h>

#include <array>
#include <chrono>
#include <functional>
#include <stdexcept>

#include "frame.hpp"
#include "json_codec.hpp"
#include "request_handler.hpp"

namespace lc {

namespace asio = boost::asio;
using asio::ip::tcp;
using boost::system::error_code;

namespace {

// Closes a socket politely: stops sending, reads (and drops) what the peer still sends until it
// closes or linger_s passes, then closes. This keeps a last reply from being lost to a TCP reset.
void close_gracefully(std::shared_ptr<tcp::socket> socket, double linger_s = 2.0) {
  error_code ignored;
  socket->shutdown(tcp::socket::shutdown_send, ignored);
  auto timer = std::make_shared<asio::steady_timer>(socket->get_executor());
  timer->expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(linger_s)));
  timer->async_wait([socket](const error_code& ec) {
    if (ec) return;  // cancelled: the drain finished first
    error_code ignored_close;
    socket->close(ignored_close);
  });
  auto buffer = std::make_shared<std::array<char, 4096>>();
  auto drain = std::make_shared<std::function<void()>>();
  *drain = [socket, timer, buffer, drain]() {
    socket->async_read_some(asio::buffer(*buffer), [socket, timer, buffer, drain](const error_code& ec, std::size_t) {
      if (!ec) {
        (*drain)();
        return;
      }
      timer->cancel();
      error_code ignored_close;
      socket->close(ignored_close);
      *drain = nullptr;  // break the self-reference
    });
  };
  (*drain)();
}

std::string peer_name(const tcp::socket& socket) {
  error_code ec;
  const auto endpoint = socket.remote_endpoint(ec);
  if (ec) return "unknown peer";
  return endpoint.address().to_string() + ":" + std::to_string(endpoint.port());
}

}  // namespace

struct BridgeServer::Impl : std::enable_shared_from_this<BridgeServer::Impl> {
  Environment& env;             // the served environment
  BridgeServerOptions options;  // bind address, port, idle timeout
  asio::io_context io;          // the event loop
  tcp::acceptor acceptor{io};   // listening socket
  bool client_active = false;   // a client is being served
  std::weak_ptr<tcp::socket> active_socket;  // the served client's connection
  std::shared_ptr<tcp::socket> waiting;      // a client that arrived while another was served
  asio::steady_timer waiting_timer{io};      // ends the waiting client's grace period
  BridgeServerStats stats;      // counters

  Impl(Environment& environment, BridgeServerOptions opts) : env(environment), options(std::move(opts)) {}

  void accept_next();
  void reject_busy(std::shared_ptr<tcp::socket> socket);
  void start_serving(std::shared_ptr<tcp::socket> socket);
  void client_left();
};

namespace {

// One served client connection: reads frames, answers each, until the client leaves or is dropped.
class ClientConnection : public std::enable_shared_from_this<ClientConnection> {
 public:
  ClientConnection(std::shared_ptr<BridgeServer::Impl> server, std::shared_ptr<tcp::socket> socket)
      : server_(std::move(server)),
        socket_(std::move(socket)),
        handler_(server_->env),
        idle_timer_(socket_->get_executor()),
        peer_(peer_name(*socket_)) {}

  void start() {
    spdlog::info("client {} connected", peer_);
    read_header();
  }

 private:
  void arm_idle_timer() {
    if (server_->options.idle_timeout_s <= 0) return;
    idle_timer_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(server_->options.idle_timeout_s)));
    idle_timer_.async_wait([self = shared_from_this()](const error_code& ec) {
      if (ec) return;
      spdlog::warn("client {} silent for {} s: dropped", self->peer_, self->server_->options.idle_timeout_s);
      error_code ignored;
      self->socket_->close(ignored);
    });
  }

  void read_header() {
    arm_idle_timer();
    asio::async_read(*socket_, asio::buffer(header_),
                     [self = shared_from_this()](const error_code& ec, std::size_t) { self->on_header(ec); });
  }

  void on_header(const error_code& ec) {
    if (ec) return finish(ec == asio::error::eof ? "disconnected" : "connection lost: " + ec.message());
    const CheckedFrameHeader checked = check_frame_header(header_.data());
    if (checked.error_code) return send(Reply{error_reply_text(*checked.error_code, checked.error_message), true, true});
    const std::uint32_t n = checked.payload_bytes;
    payload_.resize(n);
    asio::async_read(*socket_, asio::buffer(payload_.data(), n),
                     [self = shared_from_this()](const error_code& read_ec, std::size_t) { self->on_payload(read_ec); });
  }

  void on_payload(const error_code& ec) {
    if (ec) return finish("disconnected in the middle of a frame: " + ec.message());
    idle_timer_.cancel();
    send(handler_.handle(payload_));
  }

  void send(Reply reply) {
    ++server_->stats.requests;
    if (reply.is_error) {
      ++server_->stats.error_replies;
      spdlog::debug("client {}: error reply {}", peer_, reply.payload);
    }
    out_.clear();
    try {
      append_frame(out_, reply.payload);
    } catch (const std::length_error& e) {
      out_.clear();
      reply.close_connection = false;
      append_frame(out_, error_reply_text("bad_request", std::string("reply not sent: ") + e.what()));
    }
    close_after_ = reply.close_connection;
    asio::async_write(*socket_, asio::buffer(out_), [self = shared_from_this()](const error_code& ec, std::size_t) {
      if (ec) return self->finish("connection lost while replying: " + ec.message());
      if (self->close_after_) return self->finish("closed by the bridge after its reply", true);
      self->read_header();
    });
  }

  void finish(const std::string& why, bool graceful = false) {
    if (finished_) return;
    finished_ = true;
    idle_timer_.cancel();
    spdlog::info("client {} ({}) left: {}; {} steps served", peer_,
                 handler_.client_name().empty() ? "no hello" : handler_.client_name(), why, handler_.steps_served());
    if (graceful) {
      close_gracefully(socket_);
    } else {
      error_code ignored;
      socket_->close(ignored);
    }
    server_->client_left();
  }

  std::shared_ptr<BridgeServer::Impl> server_;  // the server (clears client_active when done)
  std::shared_ptr<tcp::socket> socket_;         // the connection
  RequestHandler handler_;                      // protocol state of this connection
  asio::steady_timer idle_timer_;               // drops a silent client
  std::string peer_;                            // "ip:port" of the client, for logs
  std::array<std::uint8_t, kFrameHeaderBytes> header_{};  // incoming frame header
  std::string payload_;                         // incoming payload
  std::string out_;                             // outgoing frame
  bool close_after_ = false;                    // close after the reply being written
  bool finished_ = false;                       // finish() ran
};

}  // namespace

void BridgeServer::Impl::reject_busy(std::shared_ptr<tcp::socket> socket) {
  ++stats.clients_rejected;
  ++stats.requests;
  ++stats.error_replies;
  spdlog::warn("client {} rejected: another client is being served", peer_name(*socket));
  auto frame = std::make_shared<std::string>();
  append_frame(*frame, error_reply_text("busy", "the bridge is serving another client; try again later"));
  asio::async_write(*socket, asio::buffer(*frame), [socket, frame](const error_code& ec, std::size_t) {
    if (ec) {
      error_code ignored;
      socket->close(ignored);
      return;
    }
    close_gracefully(socket);
  });
}

void BridgeServer::Impl::start_serving(std::shared_ptr<tcp::socket> socket) {
  client_active = true;
  active_socket = socket;
  ++stats.clients_served;
  std::make_shared<ClientConnection>(shared_from_this(), std::move(socket))->start();
}

void BridgeServer::Impl::client_left() {
  client_active = false;
  if (waiting) {
    waiting_timer.cancel();
    auto next = std::move(waiting);
    waiting.reset();
    start_serving(std::move(next));
  }
}

void BridgeServer::Impl::accept_next() {
  auto socket = std::make_shared<tcp::socket>(io);
  acceptor.async_accept(*socket, [self = shared_from_this(), socket](const error_code& ec) {
    if (ec == asio::error::operation_aborted) return;
    if (!ec) {
      error_code ignored;
      socket->set_option(tcp::no_delay(true), ignored);
      if (!self->client_active) {
        self->start_serving(socket);
      } else if (!self->waiting) {
        self->waiting = socket;
        self->waiting_timer.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(self->options.busy_grace_s)));
        self->waiting_timer.async_wait([self](const error_code& timer_ec) {
          if (timer_ec || !self->waiting) return;
          self->reject_busy(std::move(self->waiting));
          self->waiting.reset();
        });
      } else {
        self->reject_busy(socket);
      }
    } else {
      spdlog::warn("accept failed: {}", ec.message());
    }
    self->accept_next();
  });
}

BridgeServer::BridgeServer(Environment& env, BridgeServerOptions options)
    : impl_(std::make_shared<Impl>(env, std::move(options))) {
  const std::string where = impl_->options.bind_address + ":" + std::to_string(impl_->options.port);
  error_code ec;
  const auto address = asio::ip::make_address(impl_->options.bind_address, ec);
  if (ec) throw std::runtime_error("cannot listen on " + where + ": bad bind address (" + ec.message() + ")");
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(impl_->options.port));
  impl_->acceptor.open(endpoint.protocol(), ec);
  if (!ec) impl_->acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) impl_->acceptor.bind(endpoint, ec);
  if (!ec) impl_->acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) {
    throw std::runtime_error("cannot listen on " + where + ": " + ec.message() +
                             (ec == asio::error::address_in_use ? " (port already in use)" : ""));
  }
  impl_->accept_next();
}

BridgeServer::~BridgeServer() {
  error_code ignored;
  impl_->acceptor.close(ignored);
  if (auto socket = impl_->active_socket.lock()) socket->close(ignored);
  if (impl_->waiting) impl_->waiting->close(ignored);
  impl_->waiting_timer.cancel();
  impl_->io.restart();
  impl_->io.poll();  // runs the aborted handlers, which release their references to impl_
}

int BridgeServer::port() const { return impl_->acceptor.local_endpoint().port(); }

void BridgeServer::run() {
  impl_->io.restart();
  for (;;) {
    try {
      impl_->io.run();  // returns after stop()
      return;
    } catch (const std::exception& e) {
      // A handler failed unexpectedly: log it and keep serving (the affected client's requests may be lost).
      spdlog::error("internal error while serving: {}", e.what());
    }
  }
}

void BridgeServer::stop() { impl_->io.stop(); }

boost::asio::io_context& BridgeServer::io() { return impl_->io; }

BridgeServerStats BridgeServer::stats() const { return impl_->stats; }

}  // namespace lc
