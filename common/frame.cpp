#include "frame.hpp"

#include <stdexcept>

namespace lc {

std::array<std::uint8_t, kFrameHeaderBytes> encode_frame_header(std::uint32_t payload_bytes) {
  return {static_cast<std::uint8_t>(payload_bytes >> 24), static_cast<std::uint8_t>(payload_bytes >> 16),
          static_cast<std::uint8_t>(payload_bytes >> 8), static_cast<std::uint8_t>(payload_bytes)};
}

std::uint32_t decode_frame_header(const std::uint8_t* header) {
  return (std::uint32_t{header[0]} << 24) | (std::uint32_t{header[1]} << 16) |
         (std::uint32_t{header[2]} << 8) | std::uint32_t{header[3]};
}

std::optional<std::string> frame_length_error(std::uint32_t payload_bytes) {
  if (payload_bytes == 0) return std::string("empty_frame");
  if (payload_bytes > kMaxFramePayloadBytes) return std::string("frame_too_large");
  return std::nullopt;
}

CheckedFrameHeader check_frame_header(const std::uint8_t* header) {
  CheckedFrameHeader checked;
  checked.payload_bytes = decode_frame_header(header);
  checked.error_code = frame_length_error(checked.payload_bytes);
  if (checked.error_code)
    checked.error_message =
        checked.payload_bytes == 0
            ? "frame declares a payload of 0 bytes (payloads are 1 to 1048576 bytes); closing"
            : "frame declares a payload of " + std::to_string(checked.payload_bytes) +
                  " bytes, over the limit of 1048576; closing";
  return checked;
}

void append_frame(std::string& out, std::string_view payload) {
  if (payload.size() > kMaxFramePayloadBytes)
    throw std::length_error("frame payload of " + std::to_string(payload.size()) +
                            " bytes exceeds the limit of " + std::to_string(kMaxFramePayloadBytes) +
                            " bytes");
  const auto header = encode_frame_header(static_cast<std::uint32_t>(payload.size()));
  out.append(reinterpret_cast<const char*>(header.data()), header.size());
  out.append(payload);
}

}  // namespace lc
