// What the socket fuzz sends: byte streams of random, truncated, oversized, zero-length and mutated
// valid frames, each with what the bridge must do with it (pure generation, no I/O).
#pragma once

#include <cstdint>
#include <random>
#include <string>

namespace lc::fuzz {

// One attacking connection's bytes and what they imply.
struct Attack {
  std::string kind;          // name of the generator, for the counts
  std::string bytes;         // sent as they are
  int whole_frames = 0;      // frames in bytes that the bridge reads whole (each owes a reply, if served)
  bool ends_in_frame_error = false;  // bytes end with a 0 or > 1 MiB length prefix (reply, then close)
  bool read_replies = true;  // read and check the replies; false: close right after sending
};

// A random attack; rng decides everything, so a seed replays the same attacks.
Attack make_attack(std::mt19937_64& rng);

}  // namespace lc::fuzz
