#include "xvfb_display.hpp"

#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <thread>

namespace lc::test {

XvfbDisplay::XvfbDisplay(const std::string& log_path, const std::string& screen, double timeout_s) {
  namespace fs = std::filesystem;
  for (int n = 90; n < 250; ++n) {
    const std::string number = std::to_string(n);
    const fs::path socket = fs::path("/tmp/.X11-unix") / ("X" + number);
    const fs::path lock = fs::path("/tmp") / (".X" + number + "-lock");
    if (fs::exists(socket) || fs::exists(lock)) continue;
    auto proc = std::make_unique<ChildProcess>(
        std::vector<std::string>{"Xvfb", ":" + number, "-screen", "0", screen, "-nolisten", "tcp"}, log_path);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (proc->running() && !fs::exists(socket) && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (proc->running() && fs::exists(socket)) {
      proc_ = std::move(proc);
      name_ = ":" + number;
      return;
    }
    // Taken meanwhile by another server, or Xvfb failed: try the next number (Xvfb's log says why).
  }
  throw std::runtime_error("no Xvfb display could be started (is Debian's xvfb installed? log: " + log_path + ")");
}

}  // namespace lc::test
