// Framing of the bridge socket (PROTOCOL.md): a 4-byte big-endian payload length, then the payload.
// Pure byte logic here; the blocking socket I/O is in frame_io.hpp.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace lc {

// Largest payload a frame may carry, bytes (1 MiB).
inline constexpr std::uint32_t kMaxFramePayloadBytes = 1u << 20;

// Size of the length prefix, bytes.
inline constexpr std::size_t kFrameHeaderBytes = 4;

// Encodes a payload length as the 4-byte big-endian frame header.
std::array<std::uint8_t, kFrameHeaderBytes> encode_frame_header(std::uint32_t payload_bytes);

// Decodes a 4-byte big-endian frame header into the payload length, bytes.
std::uint32_t decode_frame_header(const std::uint8_t* header);

// The PROTOCOL.md error code for a declared payload length ("empty_frame", "frame_too_large"), or none.
std::optional<std::string> frame_length_error(std::uint32_t payload_bytes);

// A frame header as the bridge reads it: the declared payload length, or why the frame cannot be read.
struct CheckedFrameHeader {
  std::uint32_t payload_bytes = 0;        // declared payload length, bytes
  std::optional<std::string> error_code;  // "empty_frame" / "frame_too_large" (connection closes), or none
  std::string error_message;              // message of that error reply (empty without error)
};

// Decodes a 4-byte header and checks its length against the protocol's limits (no I/O).
CheckedFrameHeader check_frame_header(const std::uint8_t* header);

// Appends one whole frame (header + payload) to out; throws std::length_error over the limit.
void append_frame(std::string& out, std::string_view payload);

}  // namespace lc
