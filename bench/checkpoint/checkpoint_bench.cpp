// Measures what a checkpoint with a full replay buffer costs the training loop: the pause the trainer takes
// (serialising the agent into memory, PasacAgent::checkpoint_payload) against the reference, a synchronous
// save that also checksums, writes and fsyncs the file before training could go on (save_checkpoint).
// usage: checkpoint_bench [--capacity 1000000] [--rounds 5] [--dir DIR]
// Prints one line per round, then: bench checkpoint: transitions=N file_mb=F pause_ms=P sync_save_ms=S ratio=S/P
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "pasac_agent.hpp"
#include "random_transitions.hpp"

namespace {

using lc::agent::PasacAgent;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}


}  // namespace

int main(int argc, char** argv) {
  long capacity = 1000000;
  int rounds = 5;
  std::string dir = "runs/bench_checkpoint";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "usage: checkpoint_bench [--capacity N] [--rounds N] [--dir DIR]\n");
      return 2;
    }
    if (arg == "--capacity") capacity = std::atol(argv[++i]);
    else if (arg == "--rounds") rounds = std::atoi(argv[++i]);
    else if (arg == "--dir") dir = argv[++i];
    else {
      std::fprintf(stderr, "unknown argument %s\nusage: checkpoint_bench [--capacity N] [--rounds N] [--dir DIR]\n", arg.c_str());
      return 2;
    }
  }
  if (capacity < 1000 || rounds < 1) {
    std::fprintf(stderr, "--capacity must be >= 1000 and --rounds >= 1\n");
    return 2;
  }
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/bench.ckpt";
  lc::agent::PasacConfig config;  // paper defaults: PASAC-PIDLag, 256 x 256 networks
  config.buffer_capacity = capacity;
  const std::vector<double> low{0, 0, 0, 0, 0, 0, 0, 0, 0, -9.8};
  const std::vector<double> high{16.67, 200, 16.67, 200, 16.67, 200, 16.67, 200, 16.67, 5.0};
  PasacAgent agent(config, low, high);
  lc::agent::Rng rng(1);
  lc::bench::fill_random_transitions(agent, capacity, rng);
  std::vector<double> pause_ms, write_ms, sync_ms;
  std::size_t bytes = 0;
  std::string payload;
  for (int r = 0; r < rounds; ++r) {
    // What the trainer does: serialise (training paused), then write on the writer thread (timed apart).
    // (From the second round on it serialises into the storage of the previous payload, as the trainer does.)
    auto t = Clock::now();
    payload = agent.checkpoint_payload(true, std::move(payload));
    pause_ms.push_back(ms_since(t));
    t = Clock::now();
    PasacAgent::write_checkpoint_file(path, payload);
    write_ms.push_back(ms_since(t));
    bytes = payload.size();
    // The reference: the whole save on the training thread.
    t = Clock::now();
    agent.save_checkpoint(path, true);
    sync_ms.push_back(ms_since(t));
    std::printf("round %d: pause %.1f ms, background write %.1f ms, synchronous save %.1f ms\n", r + 1, pause_ms.back(),
                write_ms.back(), sync_ms.back());
  }
  std::filesystem::remove(path);
  const double first_pause = pause_ms.front();
  // The first round pays for fresh pages; the trainer pays that once per run, so its later rounds count.
  if (rounds > 1) pause_ms.erase(pause_ms.begin());
  const double p = median(pause_ms), s = median(sync_ms);
  std::printf("bench checkpoint: transitions=%ld file_mb=%.1f pause_ms=%.1f background_write_ms=%.1f sync_save_ms=%.1f "
              "ratio=%.1f (medians; first_pause_ms=%.1f with fresh pages)\n",
              capacity, static_cast<double>(bytes) / 1e6, p, median(write_ms), s, s / p, first_pause);
  return 0;
}
