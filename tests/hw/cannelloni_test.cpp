#include "hw/cannelloni.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace hw {
namespace {

using Bytes = std::vector<uint8_t>;

TEST(CannelloniTest, OneFrameEncodesToTheDocumentedLayout) {
  const CanFrame f = MakeFrame(0x001, {0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x07, 0xFF});
  const Bytes wire = EncodeCannelloni(std::span(&f, 1), 42);
  // version 2, op DATA, seq 42, count 0x0001, id 0x00000001, len 8, data.
  const Bytes expected{2,    0,    42,   0x00, 0x01, 0x00, 0x00, 0x00, 0x01,
                       0x08, 0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x07, 0xFF};
  EXPECT_EQ(wire, expected);
  CannelloniPacket packet;
  std::string error;
  ASSERT_TRUE(DecodeCannelloni(wire, &packet, &error)) << error;
  EXPECT_EQ(packet.seq, 42);
  ASSERT_EQ(packet.frames.size(), 1u);
  EXPECT_EQ(packet.frames[0], f);
}

TEST(CannelloniTest, ManyFramesWithExtendedIdsRtrAndFdRoundTrip) {
  std::vector<CanFrame> frames;
  frames.push_back(MakeFrame(0x7FF, {1, 2, 3}));
  frames.push_back(MakeFrame(0x12345678, {0xAA, 0xBB}, /*extended=*/true));
  CanFrame rtr = MakeFrame(0x123, {});
  rtr.id |= kCanRtrFlag;
  rtr.len = 4;  // an RTR frame's DLC, no data on the wire
  frames.push_back(rtr);
  CanFrame fd;
  fd.id = 0x55;
  fd.fd = true;
  fd.fd_flags = 0x01;
  fd.len = 12;
  for (int i = 0; i < 12; ++i) fd.data[i] = static_cast<uint8_t>(0xC0 + i);
  frames.push_back(fd);
  frames.push_back(MakeFrame(0x000, {}));
  const Bytes wire = EncodeCannelloni(frames, 255);
  // Header 5, then 5+3, 5+2, 5+0 (RTR), 5+1+12 (FD flags byte), 5+0.
  EXPECT_EQ(wire.size(), 5u + 8 + 7 + 5 + 18 + 5);
  // The extended id goes out big-endian with its EFF flag: 0x92345678.
  EXPECT_EQ(wire[13], 0x92);
  EXPECT_EQ(wire[14], 0x34);
  EXPECT_EQ(wire[15], 0x56);
  EXPECT_EQ(wire[16], 0x78);
  // The FD frame's len byte carries 0x80.
  EXPECT_EQ(wire[5 + 8 + 7 + 5 + 4], 0x80 | 12);
  CannelloniPacket packet;
  std::string error;
  ASSERT_TRUE(DecodeCannelloni(wire, &packet, &error)) << error;
  EXPECT_EQ(packet.seq, 255);
  ASSERT_EQ(packet.frames.size(), frames.size());
  for (size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(packet.frames[i], frames[i]) << i;
  EXPECT_TRUE(packet.frames[1].extended());
  EXPECT_EQ(packet.frames[1].can_id(), 0x12345678u);
  EXPECT_TRUE(packet.frames[2].remote());
}

TEST(CannelloniTest, EmptyDatagramDecodesToNoFrames) {
  const Bytes wire = EncodeCannelloni({}, 3);
  EXPECT_EQ(wire, (Bytes{2, 0, 3, 0, 0}));
  CannelloniPacket packet;
  std::string error;
  EXPECT_TRUE(DecodeCannelloni(wire, &packet, &error));
  EXPECT_TRUE(packet.frames.empty());
}

void ExpectRejected(const Bytes& wire, const std::string& why_contains) {
  CannelloniPacket packet;
  std::string error;
  EXPECT_FALSE(DecodeCannelloni(wire, &packet, &error));
  EXPECT_NE(error.find(why_contains), std::string::npos) << error;
}

TEST(CannelloniTest, MalformedDatagramsAreRejected) {
  const CanFrame f = MakeFrame(0x002, {1, 2, 3, 4, 5, 6, 7, 8});
  const Bytes good = EncodeCannelloni(std::span(&f, 1), 0);

  ExpectRejected({}, "shorter");
  ExpectRejected({2, 0, 0, 0}, "shorter");
  Bytes wrong_version = good;
  wrong_version[0] = 1;
  ExpectRejected(wrong_version, "version");
  Bytes wrong_op = good;
  wrong_op[1] = 1;  // ACK
  ExpectRejected(wrong_op, "op code");
  Bytes count_too_big = good;
  count_too_big[4] = 2;
  ExpectRejected(count_too_big, "count");
  Bytes count_huge = good;
  count_huge[3] = 0xFF;
  count_huge[4] = 0xFF;
  ExpectRejected(count_huge, "count");
  Bytes truncated_data(good.begin(), good.end() - 3);
  ExpectRejected(truncated_data, "data bytes");
  Bytes too_long = good;
  too_long[9] = 9;  // a classic frame of 9 bytes
  ExpectRejected(too_long, "length");
  Bytes leftover = good;
  leftover.push_back(0);
  ExpectRejected(leftover, "left over");
  Bytes fd_no_flags{2, 0, 0, 0, 1, 0, 0, 0, 1, 0x88};
  ExpectRejected(fd_no_flags, "flags");
}

// Random bytes never crash the decoder and never yield an impossible frame.
TEST(CannelloniTest, RandomDatagramsNeverCrash) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> length(0, 64);
  CannelloniPacket packet;
  std::string error;
  int accepted = 0;
  for (int i = 0; i < 20000; ++i) {
    Bytes wire(length(rng));
    for (auto& b : wire) b = static_cast<uint8_t>(byte(rng));
    // Make most of them look like the header so the frame parser is exercised.
    if (wire.size() >= 2 && i % 4 != 0) {
      wire[0] = 2;
      wire[1] = 0;
    }
    if (wire.size() >= 5 && i % 2 == 0) {
      wire[3] = 0;
      wire[4] = static_cast<uint8_t>(i % 5);
    }
    if (DecodeCannelloni(wire, &packet, &error)) {
      ++accepted;
      for (const CanFrame& f : packet.frames) EXPECT_LE(f.len, f.fd ? kCanFdMaxLen : kCanMaxLen);
    }
  }
  // Some random datagrams are well formed by chance (count 0, or a short frame that fits exactly).
  EXPECT_GT(accepted, 0);
}

}  // namespace
}  // namespace hw
