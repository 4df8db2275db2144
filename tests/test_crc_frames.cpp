// CRC check values, the firmware's and the public drive code's frames byte for byte,
// and the stream decoder's robustness.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "baleka/bus/amc_frame.hpp"
#include "baleka/bus/crc.hpp"
#include "baleka/firmware/firmware.hpp"

using namespace baleka;
using namespace baleka::amc;

namespace {
std::vector<std::uint8_t> hex(const std::string& s) {
  std::vector<std::uint8_t> v;
  std::string h;
  for (char c : s)
    if (c != ' ') h += c;
  for (std::size_t i = 0; i + 1 < h.size(); i += 2)
    v.push_back(static_cast<std::uint8_t>(std::stoul(h.substr(i, 2), nullptr, 16)));
  return v;
}
std::vector<std::uint8_t> vec(const Bytes& b) {
  return {b.data(), b.data() + b.size()};
}
std::vector<Frame> decode_all(FrameKind k, const std::vector<std::uint8_t>& bytes) {
  StreamDecoder d(k);
  std::vector<Frame> out;
  d.feed(bytes.data(), bytes.size(), [&](const Frame& f) { out.push_back(f); });
  return out;
}
}  // namespace

TEST(Crc, PublishedCheckValues) {
  const std::string s = "123456789";
  const auto* p = reinterpret_cast<const std::uint8_t*>(s.data());
  EXPECT_EQ(crc16_xmodem(p, 9), 0x31C3);
  EXPECT_EQ(crc16_ccitt_false(p, 9), 0x29B1);
  // A frame followed by its CRC (high byte first) checks to zero.
  const auto f = hex("A5FF30010001F37E");
  EXPECT_EQ(crc16_xmodem(f.data(), f.size()), 0);
}

TEST(Frames, FirmwareFramesByteForByte) {
  // docs/rig_firmware.md#frames (14-byte padded frames of the final firmware).
  EXPECT_EQ(vec(encode_write_i32(0b0011, kCurrentCommand, current_to_command(1.0), 14)),
            hex("A53F0E450202D919 22020000B446"));
  EXPECT_EQ(vec(encode_write_u16(0b0001, kControlWord, 1, 14)),
            hex("A53F06010001CBB6010033310000"));
  EXPECT_EQ(vec(encode_write_u16(0b0010, kWriteAccess, 0x000F, 14)),
            hex("A53F0A07000136240F00103E0000"));
  EXPECT_EQ(vec(encode_write_u16(0b0100, kControlWord, 0, 14)),
            hex("A53F120100011AE0000000000000"));
  EXPECT_EQ(vec(encode_write_i32(0b0000, kControlWord, 8, 14)),
            hex("A53F0201000231240800000085C3"));
  EXPECT_EQ(vec(encode_read(0b1100, kMeasuredCurrent, 1, 14)), hex("A53F311003019772000000000000"));
  EXPECT_EQ(vec(encode_read(0b1111, kMeasuredPosition, 2, 14)),
            hex("A53F3D120002D310000000000000"));
  EXPECT_EQ(vec(encode_read(0b0101, kMeasuredVelocity, 2, 14)),
            hex("A53F151102025EAF000000000000"));
  EXPECT_EQ(vec(encode_write_u16(0b1001, kConfigSet, 1, 14)), hex("A53F26D10001996C010033310000"));
}

TEST(Frames, PublicDriveCodeFrames) {
  // docs/amc_drive.md#frames (frames that ran on hardware, and computed examples).
  EXPECT_EQ(vec(encode_write_u16(0, kWriteAccess, 0x00FF)), hex("A53F020700 01B3E7FF0003FF"));
  EXPECT_EQ(vec(encode_write_u16(0, kControlWord, 0)), hex("A53F0201000101470000 0000"));
  EXPECT_EQ(vec(encode_write_u16(0, kControlWord, 1)), hex("A53F02010001014701003331"));
  EXPECT_EQ(vec(encode_write_i32(0, kPositionCommand, 0)), hex("A53F02450002F049000000000000"));
  EXPECT_EQ(vec(encode_write_i32(0, kPositionCommand, 0x000AAAAB)),
            hex("A53F02450002F049ABAA0A0061FF"));
  EXPECT_EQ(vec(encode_read(0, kMeasuredVelocity, 2)), hex("A53F011102028FF9"));
  EXPECT_EQ(vec(encode_read(0, kMeasuredCurrent, 1)), hex("A53F01100301BB9B"));
  EXPECT_EQ(vec(encode_read(0, kCurrentDemand, 1)), hex("A53F0110020188AA"));
  EXPECT_EQ(vec(encode_write_i32(5, kCurrentCommand, 8192)), hex("A53F16450202477D0020000086C6"));
  EXPECT_EQ(vec(encode_reply(5, kComplete, 0, 0, nullptr)), hex("A5FF14010000 1EE0"));
  const std::uint8_t pos[4] = {0xA0, 0x86, 0x01, 0x00};
  EXPECT_EQ(vec(encode_reply(6, kComplete, 0, 2, pos)), hex("A5FF1A0100029CF8A0860100 50BD"));
  // The firmware's early ack constant.
  EXPECT_EQ(vec(encode_reply(0, kComplete, 0, 0, nullptr)), hex("A5FF00010000CFB6"));
}

TEST(Frames, DecodeBackAndUnits) {
  const auto req =
      decode_all(FrameKind::request, vec(encode_write_i32(3, kCurrentCommand, 546, 14)));
  ASSERT_EQ(req.size(), 1u);
  EXPECT_EQ(req[0].seq, 3);
  EXPECT_EQ(req[0].cmd, kCmdWrite);
  EXPECT_EQ(req[0].index, 0x45);
  EXPECT_EQ(req[0].offset, 0x02);
  EXPECT_EQ(req[0].data_i32(), 546);
  EXPECT_NEAR(command_to_current(546), 1.0, 1.0 / 546);
  EXPECT_EQ(current_to_dc1(60.0), 8192);
  EXPECT_NEAR(dc1_to_current(current_to_dc1(-12.5)), -12.5, 60.0 / 8192);
  // DS1: 800 rpm at 8000 counts/rev = 106667 counts/s -> 0x000AAAAB (S7).
  EXPECT_EQ(counts_per_s_to_ds1(800.0 / 60.0 * 8000.0), 0x000AAAAB);
  const auto rep = decode_all(FrameKind::reply, hex("A5FF1A0100029CF8A086010050BD"));
  ASSERT_EQ(rep.size(), 1u);
  EXPECT_EQ(rep[0].data_i32(), 100000);
  EXPECT_EQ(rep[0].status1(), kComplete);
}

TEST(Decoder, DetectsEverySingleBitFlip) {
  const auto good = vec(encode_write_i32(3, kCurrentCommand, -123456));
  for (std::size_t bit = 0; bit < good.size() * 8; ++bit) {
    auto bad = good;
    bad[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    const auto got = decode_all(FrameKind::request, bad);
    for (const auto& f : got)  // anything decoded must not be a corrupted copy of the frame
      EXPECT_FALSE(f.index == 0x45 && f.data_i32() != -123456) << "bit " << bit;
    EXPECT_TRUE(got.empty()) << "bit " << bit;
  }
}

TEST(Decoder, FindsExactlyTheFramesInRandomGarbage) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> byte(0, 255), len(0, 40);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::uint8_t> stream;
    std::vector<std::int32_t> sent;
    for (int k = 0; k < 10; ++k) {
      const int g = len(rng);
      for (int i = 0; i < g; ++i) {
        int b = byte(rng);
        if (b == 0xA5) b = 0xA4;  // garbage may not forge a start byte...
        stream.push_back(static_cast<std::uint8_t>(b));
      }
      const std::int32_t v = static_cast<std::int32_t>(rng());
      sent.push_back(v);
      const auto f = vec(encode_write_i32(static_cast<std::uint8_t>(k & 15), kCurrentCommand, v));
      stream.insert(stream.end(), f.begin(), f.end());
    }
    const auto got = decode_all(FrameKind::request, stream);
    ASSERT_EQ(got.size(), sent.size()) << trial;
    for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].data_i32(), sent[i]);
  }
  // ...and with start bytes in the garbage too, the frames still all come through.
  std::vector<std::uint8_t> stream = {0xA5, 0xA5, 0x3F, 0xA5, 0x00, 0xA5};
  const auto f = vec(encode_read(1, kMeasuredPosition, 2));
  stream.insert(stream.end(), f.begin(), f.end());
  stream.push_back(0xA5);
  stream.insert(stream.end(), f.begin(), f.end());
  EXPECT_EQ(decode_all(FrameKind::request, stream).size(), 2u);
}

TEST(Decoder, RejectsBadAddressLengthAndCrc) {
  StreamDecoder d(FrameKind::reply);
  std::size_t n = 0;
  const auto req = vec(encode_read(1, kMeasuredPosition, 2));  // address 3F: not a reply
  d.feed(req.data(), req.size(), [&](const Frame&) { ++n; });
  EXPECT_EQ(n, 0u);
  EXPECT_GT(d.counters().bad_address, 0u);
  auto big = hex("A5FF000100FF");  // 255 words: too long
  d.feed(big.data(), big.size(), [&](const Frame&) { ++n; });
  EXPECT_GT(d.counters().bad_length, 0u);
  EXPECT_EQ(n, 0u);
}

TEST(FirmwareParser, AcceptsAHeaderCorruptedReplyTheDecoderRejects) {
  const std::uint8_t pos[4] = {0x10, 0x27, 0x00, 0x00};  // 10000 counts
  auto reply = vec(encode_reply(0b1111, kComplete, 0, 2, pos));
  reply[4] ^= 0x40;  // corrupt status 2: the header CRC now fails
  EXPECT_TRUE(decode_all(FrameKind::reply, reply).empty());
  DriveFeedback fb;
  std::uint64_t crc_errors = 0;
  const auto bits = Firmware::parse_buffer(reply.data(), reply.size(), 0, &fb, &crc_errors);
  EXPECT_EQ(bits, 0b010);  // the firmware checks only the data CRC: position accepted
  EXPECT_EQ(fb.counts[0], 10000);
  // A corrupted data byte is caught by both.
  reply[9] ^= 0x01;
  EXPECT_EQ(Firmware::parse_buffer(reply.data(), reply.size(), 0, &fb, &crc_errors), 0);
  EXPECT_EQ(crc_errors, 1u);
}
