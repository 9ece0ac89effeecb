// Frame header encoding and length limits (PROTOCOL.md "Framing").
#include <gtest/gtest.h>

#include "frame.hpp"

namespace lc {
namespace {

TEST(Frame, HeaderIsBigEndian) {
  const auto h = encode_frame_header(0x01020304u);
  EXPECT_EQ(h[0], 0x01);
  EXPECT_EQ(h[1], 0x02);
  EXPECT_EQ(h[2], 0x03);
  EXPECT_EQ(h[3], 0x04);
}

TEST(Frame, HeaderRoundTripsEdgeValues) {
  for (std::uint32_t n : {0u, 1u, 255u, 256u, 65535u, kMaxFramePayloadBytes, kMaxFramePayloadBytes + 1, 0xFFFFFFFFu}) {
    const auto h = encode_frame_header(n);
    EXPECT_EQ(decode_frame_header(h.data()), n) << n;
  }
}

TEST(Frame, LengthLimits) {
  EXPECT_EQ(frame_length_error(0).value_or(""), "empty_frame");
  EXPECT_FALSE(frame_length_error(1).has_value());
  EXPECT_FALSE(frame_length_error(kMaxFramePayloadBytes).has_value());
  EXPECT_EQ(frame_length_error(kMaxFramePayloadBytes + 1).value_or(""), "frame_too_large");
  EXPECT_EQ(frame_length_error(0xFFFFFFFFu).value_or(""), "frame_too_large");
}

TEST(Frame, AppendFrameWritesHeaderThenPayload) {
  std::string out = "x";
  append_frame(out, "{}");
  ASSERT_EQ(out.size(), 1u + 4u + 2u);
  EXPECT_EQ(decode_frame_header(reinterpret_cast<const std::uint8_t*>(out.data() + 1)), 2u);
  EXPECT_EQ(out.substr(5), "{}");
}

TEST(Frame, AppendFrameRefusesOversizedPayload) {
  std::string out;
  EXPECT_NO_THROW(append_frame(out, std::string(kMaxFramePayloadBytes, 'a')));
  EXPECT_THROW(append_frame(out, std::string(kMaxFramePayloadBytes + 1, 'a')), std::length_error);
}

}  // namespace
}  // namespace lc
