#include "socket_fuzz_frames.hpp"

#include <array>
#include <string_view>
#include <vector>

#include "frame.hpp"

namespace lc::fuzz {

namespace {

// Valid requests of every type, the material of the mutations.
const std::array<std::string_view, 14> kValidRequests = {
    R"({"type":"hello","protocol":1,"client":"socket_fuzz"})",
    R"({"type":"spec"})",
    R"({"type":"reset","seed":3,"density_veh_per_km":15,"density_per_lane":true,"ego_driver":"agent","time_limit_s":200})",
    R"({"type":"reset","seed":9,"density_veh_per_km":5,"ego_driver":"sumo","time_limit_s":2})",
    R"({"type":"step","accel":1.5,"lane_change":0})",
    R"({"type":"step","accel":-9.8,"lane_change":1})",
    R"({"type":"step","accel":NaN,"lane_change":0})",
    R"({"type":"step","accel":1e999,"lane_change":0})",
    R"({"type":"step"})",
    R"({"type":"close"})",
    R"({"type":"hello","protocol":2})",
    R"({"type":"reset","seed":-1})",
    R"({"type":"reset","density_veh_per_km":"Infinity"})",
    R"({"type":"jump"})",
};

std::size_t uniform(std::mt19937_64& rng, std::size_t lo, std::size_t hi) {
  return std::uniform_int_distribution<std::size_t>(lo, hi)(rng);
}

std::string header(std::uint32_t n) {
  const auto h = encode_frame_header(n);
  return std::string(reinterpret_cast<const char*>(h.data()), h.size());
}

std::string random_bytes(std::mt19937_64& rng, std::size_t n) {
  std::string s(n, '\0');
  for (auto& c : s) c = static_cast<char>(uniform(rng, 0, 255));
  return s;
}

// A valid request with a few byte flips, insertions, deletions or splices of another request.
std::string mutated_request(std::mt19937_64& rng) {
  std::string s(kValidRequests[uniform(rng, 0, kValidRequests.size() - 1)]);
  const std::size_t edits = uniform(rng, 0, 4);
  for (std::size_t e = 0; e < edits && !s.empty(); ++e) {
    const std::size_t at = uniform(rng, 0, s.size() - 1);
    switch (uniform(rng, 0, 3)) {
      case 0: s[at] = static_cast<char>(uniform(rng, 0, 255)); break;
      case 1: s.insert(s.begin() + static_cast<std::ptrdiff_t>(at), "{}[]\",:0-e.\\"[uniform(rng, 0, 12)]); break;
      case 2: s.erase(at, uniform(rng, 1, 4)); break;
      default: {
        const std::string_view other = kValidRequests[uniform(rng, 0, kValidRequests.size() - 1)];
        s.insert(at, other.substr(0, uniform(rng, 0, other.size())));
      }
    }
  }
  if (s.empty()) s = "x";
  return s;
}

void add_frame(Attack& a, const std::string& payload) {
  append_frame(a.bytes, payload);
  ++a.whole_frames;
}

}  // namespace

Attack make_attack(std::mt19937_64& rng) {
  Attack a;
  switch (uniform(rng, 0, 8)) {
    case 0:  // random bytes: whatever frames they happen to form
      a.kind = "random";
      a.bytes = random_bytes(rng, uniform(rng, 1, 2048));
      a.read_replies = false;
      break;
    case 1:  // mutated valid requests, framed correctly
      a.kind = "mutated";
      for (std::size_t i = uniform(rng, 1, 12); i > 0; --i) add_frame(a, mutated_request(rng));
      break;
    case 2:  // a session of valid requests, then a frame cut short and the connection closed
      a.kind = "truncated";
      add_frame(a, std::string(kValidRequests[0]));
      add_frame(a, std::string(kValidRequests[2]));
      a.bytes += header(static_cast<std::uint32_t>(uniform(rng, 10, 5000)));
      a.bytes += std::string(kValidRequests[4]).substr(0, uniform(rng, 0, 9));
      break;
    case 3:  // a length prefix over the limit (the payload after it is never read)
      a.kind = "oversized";
      if (uniform(rng, 0, 1)) add_frame(a, std::string(kValidRequests[0]));
      a.bytes += header(static_cast<std::uint32_t>(uniform(rng, kMaxFramePayloadBytes + 1, 0xffffffffu)));
      a.bytes += random_bytes(rng, uniform(rng, 0, 64));
      a.ends_in_frame_error = true;
      break;
    case 4:  // a zero length prefix
      a.kind = "zero_length";
      if (uniform(rng, 0, 1)) add_frame(a, std::string(kValidRequests[0]));
      a.bytes += header(0);
      a.ends_in_frame_error = true;
      break;
    case 5:  // a payload of exactly 1 MiB whose type the error reply would echo (over the frame limit)
      a.kind = "limit_payload";
      add_frame(a, std::string(kValidRequests[0]));
      add_frame(a, R"({"type":")" + std::string(kMaxFramePayloadBytes - 11, 'x') + R"("})");
      break;
    case 6:  // closes in the middle of a header
      a.kind = "mid_header";
      add_frame(a, std::string(kValidRequests[0]));
      a.bytes += header(40).substr(0, uniform(rng, 1, 3));
      break;
    case 7:  // a short valid episode start, then steps with random actions
      a.kind = "session";
      add_frame(a, std::string(kValidRequests[0]));
      add_frame(a, std::string(kValidRequests[2 + uniform(rng, 0, 1)]));
      for (std::size_t i = uniform(rng, 1, 30); i > 0; --i)
        add_frame(a, R"({"type":"step","accel":)" + std::to_string(static_cast<double>(uniform(rng, 0, 300)) / 10 - 15) +
                         R"(,"lane_change":)" + std::to_string(uniform(rng, 0, 1)) + "}");
      break;
    default:  // connects and leaves without a byte
      a.kind = "empty";
      a.read_replies = uniform(rng, 0, 1) == 1;
      break;
  }
  if (a.kind != "random" && a.kind != "empty" && uniform(rng, 0, 5) == 0) {
    a.read_replies = false;  // sometimes the client leaves without reading anything
  }
  return a;
}

}  // namespace lc::fuzz
