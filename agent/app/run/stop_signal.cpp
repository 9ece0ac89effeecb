#include "stop_signal.hpp"

#include <signal.h>

#include <atomic>

namespace lc::app {
namespace {
std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop = true; }
}  // namespace

void install_stop_signals() {
  ::signal(SIGPIPE, SIG_IGN);
  g_stop = false;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sa.sa_flags = SA_RESTART;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() { return g_stop; }

}  // namespace lc::app
