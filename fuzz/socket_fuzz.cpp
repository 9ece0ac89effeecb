// bridge_socket_fuzz: fuzzes a real traci_bridge over a real SUMO through its TCP socket. It starts sumo
// and the bridge on free loopback ports, records a reference episode with a good client, then sends
// batches of random, truncated, oversized, zero-length and mutated-valid frames from many connections
// (sequential and concurrent, some closing mid-frame) and checks every reply it reads: one well-formed
// reply per whole frame (or one `busy`), PROTOCOL.md codes, the connection closed where PROTOCOL.md says.
// After every batch the good client does hello + reset + a long partial (every 4th batch: full) episode
// and must see the reference episode again, bit for bit.
// Usage: bridge_socket_fuzz [--seconds 30] [--seed 1] [--connections 24] [--threads 8] [--check-steps 200]
// Last line: bench fuzz: target=socket ... failures=0 (exit 1 on any failure).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "child_process.hpp"
#include "env_client.hpp"
#include "frame.hpp"
#include "socket_fuzz_frames.hpp"

namespace {

using nlohmann::json;
using namespace lc;
using Clock = std::chrono::steady_clock;

struct Options {
  double seconds = 30.0;     // fuzzing time (batches start until it has passed), s
  std::uint64_t seed = 1;    // seed of the attacks
  int connections = 24;      // attacking connections per batch
  int threads = 8;           // of which this many run concurrently (the rest one after another)
  int check_steps = 200;     // steps of the good client's partial episode
};

// Counts of one run (one per thread, merged after the batch).
struct Counts {
  long connections = 0;                  // attacking connections opened
  long frames = 0;                       // whole frames sent
  long bytes = 0;                        // bytes sent
  long replies = 0;                      // reply frames read and checked
  long busy = 0;                         // connections answered busy
  long send_cut = 0;                     // sends cut short by the bridge closing first
  std::map<std::string, long> kinds;     // connections per attack kind
  std::map<std::string, long> codes;     // error replies per code
  std::vector<std::string> failures;     // what went wrong
};

// A raw loopback connection: sends bytes, reads frames with a timeout.
class Connection {
 public:
  explicit Connection(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ok_ = fd_ >= 0 && ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
    int one = 1;
    if (ok_) ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  }
  ~Connection() {
    if (fd_ >= 0) ::close(fd_);
  }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  bool ok() const { return ok_; }

  // Sends bytes; false when the bridge closed the connection first.
  bool send_all(const std::string& bytes) {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }

  enum class Read { kFrame, kClosed, kTimeout, kBadLength };
  // Reads one frame into payload.
  Read read_frame(std::string& payload, double timeout_s) {
    std::string header;
    const Read h = read_exact(header, kFrameHeaderBytes, timeout_s);
    if (h != Read::kFrame) return h;
    const CheckedFrameHeader checked = check_frame_header(reinterpret_cast<const std::uint8_t*>(header.data()));
    if (checked.error_code) return Read::kBadLength;
    const Read p = read_exact(payload, checked.payload_bytes, timeout_s);
    return p == Read::kClosed ? Read::kTimeout : p;  // a reply cut short is as bad as none
  }

 private:
  Read read_exact(std::string& out, std::size_t n, double timeout_s) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
    out.resize(n);
    std::size_t got = 0;
    while (got < n) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      if (left <= 0) return Read::kTimeout;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left)) <= 0) return Read::kTimeout;
      const ssize_t r = ::recv(fd_, out.data() + got, n - got, 0);
      if (r <= 0) return got == 0 ? Read::kClosed : Read::kTimeout;
      got += static_cast<std::size_t>(r);
    }
    return Read::kFrame;
  }

  int fd_ = -1;      // the socket
  bool ok_ = false;  // connected
};

bool is_protocol_code(const std::string& code) {
  static const std::vector<std::string> codes = {"bad_json",   "bad_request", "unknown_type",      "handshake_required",
                                                 "version_mismatch", "not_reset", "non_finite_action", "busy",
                                                 "frame_too_large",  "empty_frame", "sumo_error"};
  return std::find(codes.begin(), codes.end(), code) != codes.end();
}

// One attacking connection: send the attack's bytes, read and check its replies.
void run_attack(int port, const fuzz::Attack& attack, Counts& counts) {
  Connection c(port);
  if (!c.ok()) {
    counts.failures.push_back("cannot connect to the bridge (" + attack.kind + ")");
    return;
  }
  ++counts.connections;
  ++counts.kinds[attack.kind];
  counts.frames += attack.whole_frames;
  counts.bytes += static_cast<long>(attack.bytes.size());
  if (!c.send_all(attack.bytes)) ++counts.send_cut;  // e.g. busy, or closed after a frame error
  if (!attack.read_replies) return;                   // leaves now, maybe mid-frame or mid-reply
  const int expected = attack.whole_frames + (attack.ends_in_frame_error ? 1 : 0);
  int got = 0;
  std::string payload;
  while (got < expected) {
    const auto r = c.read_frame(payload, 15.0);
    if (r == Connection::Read::kTimeout) {
      counts.failures.push_back(attack.kind + ": no whole reply within 15 s after " + std::to_string(got) + " of " +
                                std::to_string(expected));
      return;
    }
    if (r == Connection::Read::kBadLength) {
      counts.failures.push_back(attack.kind + ": reply frame with an invalid length prefix");
      return;
    }
    if (r == Connection::Read::kClosed) {
      counts.failures.push_back(attack.kind + ": connection closed after " + std::to_string(got) + " of " +
                                std::to_string(expected) + " replies");
      return;
    }
    ++got;
    ++counts.replies;
    const json reply = json::parse(payload, nullptr, false);
    if (reply.is_discarded() || !reply.is_object() || !reply.contains("status")) {
      counts.failures.push_back(attack.kind + ": reply is not a JSON object with status: " + payload.substr(0, 200));
      return;
    }
    if (reply["status"] == "ok") {
      if (reply.value("type", "") == "close") break;  // the bridge closes after it
      continue;
    }
    const std::string code = reply.value("code", json()).is_string() ? reply["code"].get<std::string>() : "";
    if (reply["status"] != "error" || !is_protocol_code(code) || !reply.value("message", json()).is_string()) {
      counts.failures.push_back(attack.kind + ": malformed reply: " + payload.substr(0, 200));
      return;
    }
    ++counts.codes[code];
    if (code == "busy") {
      ++counts.busy;
      if (got != 1) counts.failures.push_back(attack.kind + ": busy after other replies");
      break;
    }
    if (code == "version_mismatch" || code == "frame_too_large" || code == "empty_frame") {
      if (code != "version_mismatch" && (!attack.ends_in_frame_error || got != expected))
        counts.failures.push_back(attack.kind + ": " + code + " where no frame had a bad length");
      break;
    }
  }
}

// The speed-keeping controller of the protocol tests: towards 13 m/s, brake when close, a lane change
// every 5th decision.
Action scripted(const StepResult& obs, int step) {
  double a = 0.5 * (13.0 - obs.state[kVEgo]) - (obs.state[kDF0] < 15.0 ? 3.0 : 0.0);
  a = std::clamp(a, kAccelMinMps2, kAccelMaxMps2);
  return Action{a, obs.lane_change_allowed && (step / 10) % 5 == 2 ? kChangeLane : kKeepLane};
}

bool finite_state(const StepResult& r) {
  return std::all_of(r.state.begin(), r.state.end(), [](double v) { return std::isfinite(v); });
}

// The reference episode's parameters.
ResetParams reference_params() {
  ResetParams p;
  p.seed = 42;
  p.density_veh_per_km = 15.0;
  return p;
}

// Connects the good client, retrying while the bridge is still busy with a leaving attacker.
void connect_good_client(EnvClient& client, int port) {
  for (int attempt = 0;; ++attempt) {
    try {
      client.connect("127.0.0.1", port);
      client.hello("socket_fuzz_good_client");
      return;
    } catch (const EnvError& e) {
      if ((e.code != "busy" && e.code != "connection") || attempt >= 40) throw;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
}

// Runs an episode (up to max_steps steps, 0: to its end) with the scripted controller.
std::vector<StepResult> run_episode(EnvClient& client, int max_steps) {
  std::vector<StepResult> trace{client.reset(reference_params())};
  for (int t = 0; max_steps == 0 || t < max_steps; ++t) {
    const StepResult& last = trace.back();
    if (last.terminated || last.truncated) break;
    trace.push_back(client.step(scripted(last, t)));
  }
  return trace;
}

// The good client's check after a batch: the reference episode again (its first max_steps steps).
std::string check_good_client(int port, const std::vector<StepResult>& reference, int max_steps, long& steps) {
  EnvClient client;
  std::vector<StepResult> trace;
  try {
    connect_good_client(client, port);
    trace = run_episode(client, max_steps);
    client.close();
  } catch (const EnvError& e) {
    return "good client: " + e.code + ": " + e.what();
  }
  steps += static_cast<long>(trace.size()) - 1;
  const std::size_t n = max_steps == 0 ? reference.size() : std::min<std::size_t>(reference.size(), max_steps + 1);
  if (trace.size() != n)
    return "good client: episode has " + std::to_string(trace.size()) + " observations, the reference " +
           std::to_string(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!finite_state(trace[i])) return "good client: non-finite state at step " + std::to_string(i);
    if (trace[i].state != reference[i].state)
      return "good client: state at step " + std::to_string(i) + " differs from the reference episode's";
    if (trace[i].reward != reference[i].reward || trace[i].cost != reference[i].cost)
      return "good client: reward or cost at step " + std::to_string(i) + " differs from the reference";
  }
  return "";
}

Options parse_options(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::runtime_error("option " + a + " needs a value");
      return argv[++i];
    };
    if (a == "--seconds") o.seconds = std::stod(value());
    else if (a == "--seed") o.seed = std::stoull(value());
    else if (a == "--connections") o.connections = std::stoi(value());
    else if (a == "--threads") o.threads = std::stoi(value());
    else if (a == "--check-steps") o.check_steps = std::stoi(value());
    else if (a == "-h" || a == "--help") {
      std::printf("usage: bridge_socket_fuzz [--seconds 30] [--seed 1] [--connections 24] [--threads 8] "
                  "[--check-steps 200]\n");
      std::exit(0);
    } else {
      throw std::runtime_error("unknown option " + a);
    }
  }
  if (o.seconds <= 0 || o.connections < 1 || o.threads < 0 || o.threads > o.connections || o.check_steps < 1)
    throw std::runtime_error("options out of range (--seconds > 0, 0 <= --threads <= --connections, --check-steps >= 1)");
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGPIPE, SIG_IGN);
  Options options;
  try {
    options = parse_options(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bridge_socket_fuzz: %s\n", e.what());
    return 2;
  }
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("lc_socket_fuzz_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::unique_ptr<test::SumoProcess> sumo;
  std::unique_ptr<test::ChildProcess> bridge;
  int port = 0;
  try {
    sumo = std::make_unique<test::SumoProcess>(std::string(LC_SUMO_NET_DIR) + "/lane_change.sumocfg",
                                               std::vector<std::string>{}, (dir / "sumo.log").string());
    port = test::free_tcp_port();
    bridge = std::make_unique<test::ChildProcess>(
        std::vector<std::string>{std::string(LC_BIN_DIR) + "/traci_bridge", "--sumo-port", std::to_string(sumo->port),
                                 "--port", std::to_string(port), "--work-dir", (dir / "work").string(), "--log-level",
                                 "warn"},
        (dir / "bridge.log").string());
    if (!bridge->wait_listening(port, 30.0)) throw std::runtime_error("traci_bridge did not listen");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bridge_socket_fuzz: cannot start sumo and traci_bridge: %s (logs in %s)\n", e.what(),
                 dir.c_str());
    return 1;
  }

  std::vector<StepResult> reference;
  {
    EnvClient client;
    try {
      connect_good_client(client, port);
      reference = run_episode(client, 0);
      client.close();
    } catch (const EnvError& e) {
      std::fprintf(stderr, "bridge_socket_fuzz: reference episode failed: %s: %s\n", e.code.c_str(), e.what());
      return 1;
    }
  }
  std::printf("reference episode: %zu steps, first v_ego %.3f m/s\n", reference.size() - 1,
              reference.front().state[kVEgo]);

  Counts total;
  long good_episodes = 0;
  long good_steps = 0;
  long batches = 0;
  const auto start = Clock::now();
  const auto elapsed_s = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  while (elapsed_s() < options.seconds && total.failures.empty()) {
    std::mt19937_64 rng(options.seed * 1000003u + static_cast<std::uint64_t>(batches));
    std::vector<fuzz::Attack> attacks;
    for (int i = 0; i < options.connections; ++i) attacks.push_back(fuzz::make_attack(rng));
    // One after another, then the rest concurrently.
    const int sequential = options.connections - options.threads;
    Counts batch;
    for (int i = 0; i < sequential; ++i) run_attack(port, attacks[i], batch);
    std::vector<Counts> per_thread(options.threads);
    std::vector<std::thread> workers;
    for (int t = 0; t < options.threads; ++t)
      workers.emplace_back([&, t] { run_attack(port, attacks[sequential + t], per_thread[t]); });
    for (auto& w : workers) w.join();
    per_thread.push_back(std::move(batch));
    for (const Counts& c : per_thread) {
      total.connections += c.connections;
      total.frames += c.frames;
      total.bytes += c.bytes;
      total.replies += c.replies;
      total.busy += c.busy;
      total.send_cut += c.send_cut;
      for (const auto& [k, v] : c.kinds) total.kinds[k] += v;
      for (const auto& [k, v] : c.codes) total.codes[k] += v;
      total.failures.insert(total.failures.end(), c.failures.begin(), c.failures.end());
    }
    ++batches;
    if (!bridge->running()) total.failures.push_back("traci_bridge exited during batch " + std::to_string(batches));
    if (!total.failures.empty()) break;
    const int steps = batches % 4 == 0 ? 0 : options.check_steps;
    const std::string problem = check_good_client(port, reference, steps, good_steps);
    if (!problem.empty()) total.failures.push_back("after batch " + std::to_string(batches) + ": " + problem);
    ++good_episodes;
  }
  const double seconds = elapsed_s();
  bridge.reset();
  sumo.reset();

  std::printf("attack kinds:");
  for (const auto& [k, v] : total.kinds) std::printf(" %s=%ld", k.c_str(), v);
  std::printf("\nerror replies:");
  for (const auto& [k, v] : total.codes) std::printf(" %s=%ld", k.c_str(), v);
  std::printf("\n");
  for (const auto& f : total.failures) std::printf("FAILURE: %s\n", f.c_str());
  std::printf("bench fuzz: target=socket batches=%ld connections=%ld frames=%ld bytes=%ld replies=%ld busy=%ld "
              "send_cut=%ld good_episodes=%ld good_steps=%ld failures=%zu seconds=%.1f\n",
              batches, total.connections, total.frames, total.bytes, total.replies, total.busy, total.send_cut,
              good_episodes, good_steps, total.failures.size(), seconds);
  if (!total.failures.empty()) {
    std::printf("logs kept in %s\n", dir.c_str());
    return 1;
  }
  fs::remove_all(dir);
  return 0;
}
