#include "heartbeat.hpp"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace lc {

namespace {

long long to_ms(double s) { return static_cast<long long>(std::llround(s * 1000.0)); }

}  // namespace

HeartbeatWriter::HeartbeatWriter(HeartbeatOptions options, const BridgeActivity& activity)
    : options_(std::move(options)), activity_(activity) {
  if (options_.path.empty()) return;
  thread_ = std::thread([this] { run(); });
}

HeartbeatWriter::~HeartbeatWriter() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
  ::unlink(options_.path.c_str());
}

std::string HeartbeatWriter::line(unsigned long long seq) const {
  const ActivitySnapshot s = activity_.snapshot();
  std::string what = s.what;
  for (char& c : what)
    if (c == '\n' || c == '\r') c = ' ';
  char head[160];
  std::snprintf(head, sizeof head, "pid=%d seq=%llu phase=%s phase_ms=%lld limit_ms=%lld what=", static_cast<int>(::getpid()),
                seq, bridge_phase_name(s.phase), to_ms(s.phase_s), to_ms(s.limit_s));
  return head + what;
}

bool HeartbeatWriter::write(unsigned long long seq) {
  const std::string text = line(seq) + "\n";
  const std::string tmp = options_.path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  bool ok = fd >= 0;
  if (ok) {
    ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
    ok = (::close(fd) == 0) && ok;
  }
  ok = ok && ::rename(tmp.c_str(), options_.path.c_str()) == 0;
  return ok;
}

void HeartbeatWriter::run() {
  const auto interval = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options_.interval_s));
  unsigned long long seq = 0;
  bool warned_write = false;
  bool warned_stuck = false;
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    const ActivitySnapshot s = activity_.snapshot();
    const bool stuck = s.phase == BridgePhase::kRequest && s.quiet_s > options_.stuck_limit_s;
    if (stuck) {
      if (!warned_stuck)
        spdlog::error("the bridge has been in its own code for {:.1f} s ({}): no more heartbeats to {}, so that its "
                      "supervisor restarts it", s.quiet_s, s.what, options_.path);
      warned_stuck = true;
    } else {
      warned_stuck = false;
      if (!write(++seq) && !warned_write) {
        spdlog::warn("cannot write the heartbeat file {}: {} (a supervisor reading it will take the bridge as hung)",
                     options_.path, std::strerror(errno));
        warned_write = true;
      }
    }
    wake_.wait_for(lock, interval, [this] { return stop_; });
  }
}

}  // namespace lc
