// Measures PasacAgent::update() (PASAC-PIDLag, 256x256 nets, batch 256 by default) in updates/s, and the
// resident memory of an agent whose 1e6-transition replay buffer is full.
// usage: agent_update_bench [--updates N] [--batch N] [--hidden N] [--capacity N] [--fill-buffer]
// Prints: agent_updates_per_s=X  (or, with --fill-buffer: rss_mb_full_buffer=M buffer_mb=B)
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>

#include "blas_kernel.hpp"
#include "nn/float_kernels.hpp"
#include "pasac_agent.hpp"
#include "random_transitions.hpp"

namespace {

using lc::agent::PasacAgent;

// Resident set size of this process, MB (VmRSS from /proc/self/status).
double rss_mb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return -1.0;
}

// CPU time of this process, s.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}


}  // namespace

int main(int argc, char** argv) {
  lc::platform::reexec_with_preferred_blas_core(argv, true);  // the kernels `agent train` uses
  int updates = 300, batch = 256, hidden = 256, capacity = 1000000;
  bool fill_buffer = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> int {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return std::atoi(argv[++i]);
    };
    if (arg == "--updates") updates = value();
    else if (arg == "--batch") batch = value();
    else if (arg == "--hidden") hidden = value();
    else if (arg == "--capacity") capacity = value();
    else if (arg == "--fill-buffer") fill_buffer = true;
    else {
      std::fprintf(stderr, "unknown argument %s\nusage: agent_update_bench [--updates N] [--batch N] [--hidden N] [--capacity N] [--fill-buffer]\n", arg.c_str());
      return 2;
    }
  }
  lc::agent::PasacConfig config;  // paper defaults: PASAC-PIDLag, 1e6 buffer
  config.batch_size = batch;
  config.buffer_capacity = capacity;
  config.actor_hidden = {hidden, hidden};
  config.critic_hidden = {hidden, hidden};
  const std::vector<double> low{0, 0, 0, 0, 0, 0, 0, 0, 0, -9.8};
  const std::vector<double> high{16.67, 200, 16.67, 200, 16.67, 200, 16.67, 200, 16.67, 5.0};
  PasacAgent agent(config, low, high);
  lc::agent::Rng rng(1);
  if (fill_buffer) {
    lc::bench::fill_random_transitions(agent, config.buffer_capacity, rng);
    for (int i = 0; i < 5; ++i) agent.record_episode_cost(1.0);
    for (int i = 0; i < 10; ++i) agent.update();
    std::printf("rss_mb_full_buffer=%.1f buffer_mb=%.1f\n", rss_mb(), static_cast<double>(agent.buffer().memory_bytes()) / 1e6);
    return 0;
  }
  lc::bench::fill_random_transitions(agent, 20000, rng);
  for (int i = 0; i < 10; ++i) agent.record_episode_cost(2.0);
  for (int i = 0; i < 20; ++i) agent.update();
  const double cpu0 = cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  double sink = 0.0;
  for (int i = 0; i < updates; ++i) sink += agent.update().critic.qf1_loss;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = cpu_seconds() - cpu0;
  std::printf("agent_updates_per_s=%.1f cpu_updates_per_s=%.1f updates=%d batch=%d hidden=%d loss_sum=%.3g blas_core=%s loops=%s\n",
              updates / seconds, updates / cpu, updates, batch, hidden, sink, lc::platform::blas_core_name().c_str(),
              lc::agent::nn::kernels::instruction_set());
  return 0;
}
