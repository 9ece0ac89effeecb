// Checks of the fuzz targets: a failed check prints what broke and aborts, which libFuzzer records as a
// crash with the input that caused it.
#pragma once

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

namespace lc::fuzz {

// Error codes the bridge may send (PROTOCOL.md).
inline constexpr std::array<std::string_view, 11> kBridgeErrorCodes = {
    "bad_json",  "bad_request",       "unknown_type", "handshake_required", "version_mismatch", "not_reset",
    "non_finite_action", "busy", "frame_too_large", "empty_frame",        "sumo_error"};

// Codes a client raises itself (PROTOCOL.md).
inline constexpr std::array<std::string_view, 2> kClientErrorCodes = {"connection", "bad_reply"};

// True when code is one of the bridge's error codes.
inline bool is_bridge_code(std::string_view code) {
  return std::find(kBridgeErrorCodes.begin(), kBridgeErrorCodes.end(), code) != kBridgeErrorCodes.end();
}

// Prints the broken property and aborts.
[[noreturn]] inline void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz check failed: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

// Aborts with what when ok is false.
inline void require(bool ok, const std::string& what) {
  if (!ok) fail(what);
}

}  // namespace lc::fuzz
