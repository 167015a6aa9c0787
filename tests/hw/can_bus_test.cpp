#include "hw/can_bus.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>
#include <vector>

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "hw/can_log.h"
#include "hw/cannelloni.h"
#include "hw/udp_bus.h"

#include "tests/hw/candump_log.h"
#include "tests/hw/rig.h"
#include "tests/hw/test_ports.h"

namespace hw {
namespace {

using std::chrono::milliseconds;

TEST(BusUriTest, ParsesBothForms) {
  const BusUri can = ParseBusUri("socketcan:can0");
  EXPECT_EQ(can.kind, BusUri::Kind::kSocketCan);
  EXPECT_EQ(can.interface_name, "can0");
  const BusUri udp = ParseBusUri("udp:20000@127.0.0.1:20001");
  EXPECT_EQ(udp.kind, BusUri::Kind::kUdp);
  EXPECT_EQ(udp.local_port, 20000);
  EXPECT_EQ(udp.host, "127.0.0.1");
  EXPECT_EQ(udp.remote_port, 20001);
  EXPECT_EQ(ParseBusUri("udp:0@localhost:9").local_port, 0);
}

TEST(BusUriTest, BadUrisAreUsageErrorsNamingTheUriAndTheForms) {
  for (const std::string uri :
       {"", "can0", "tcp:1@127.0.0.1:2", "socketcan:", "socketcan:a/b",
        "socketcan:waytoolonginterfacename", "udp:", "udp:1@127.0.0.1", "udp:x@127.0.0.1:2",
        "udp:70000@127.0.0.1:2", "udp:1@127.0.0.1:0", "udp:1@not-an-address:2", "udp:1:2@3"}) {
    try {
      ParseBusUri(uri);
      ADD_FAILURE() << "accepted '" << uri << "'";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("'" + uri + "'"), std::string::npos) << what;
      EXPECT_NE(what.find("socketcan:IFNAME"), std::string::npos) << what;
      EXPECT_NE(what.find("udp:LOCAL_PORT@HOST:REMOTE_PORT"), std::string::npos) << what;
    }
  }
  EXPECT_THROW(OpenBus("bogus"), std::invalid_argument);
}

// The lines of candump's log format, as can-utils' lib.c writes them, and read back by the rules of
// python-can's CanutilsLogReader.
TEST(CandumpLogTest, FormatsLikeCandumpLogAndReadsBack) {
  constexpr std::int64_t kT = 1734250000123456;  // 2024-12-15, microseconds
  const CanFrame enter = MakeFrame(0x001, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFC});
  EXPECT_EQ(FormatCandumpLog(kT, "can0", enter), "(1734250000.123456) can0 001#FFFFFFFFFFFFFFFC");
  // The direction flag that python-can reads as is_rx, and read back.
  for (const FrameDirection d : {FrameDirection::kSent, FrameDirection::kReceived}) {
    const std::string line = FormatCandumpLog(kT, "can0", enter, d);
    EXPECT_EQ(line, std::string("(1734250000.123456) can0 001#FFFFFFFFFFFFFFFC ") +
                        (d == FrameDirection::kSent ? "T" : "R"));
    const auto back = testing::ParseCandumpLine(line);
    ASSERT_TRUE(back.has_value()) << line;
    EXPECT_EQ(back->direction, d);
    EXPECT_EQ(back->frame, enter);
  }
  EXPECT_FALSE(testing::ParseCandumpLine("(1734250000.123456) can0 001#FF X").has_value());
  EXPECT_EQ(FormatCandumpLog(7, "vcan1", MakeFrame(0x1ABCDE, {0x01}, true)),
            "(0000000000.000007) vcan1 001ABCDE#01");
  EXPECT_EQ(FormatCandumpLog(kT, "can0", MakeFrame(0x7FF, {})), "(1734250000.123456) can0 7FF#");
  CanFrame rtr = MakeFrame(0x123, {});
  rtr.id |= kCanRtrFlag;
  EXPECT_EQ(FormatCandumpLog(kT, "can0", rtr), "(1734250000.123456) can0 123#R");
  rtr.len = 5;  // a requested DLC, no data
  EXPECT_EQ(FormatCandumpLog(kT, "can0", rtr), "(1734250000.123456) can0 123#R5");
  CanFrame error;
  error.id = kCanErrFlag | kCanErrBusOff;
  error.len = 8;
  EXPECT_EQ(FormatCandumpLog(kT, "can0", error),
            "(1734250000.123456) can0 20000040#0000000000000000");
  CanFrame fd = MakeFrame(0x042, {0xAB, 0xCD});
  fd.fd = true;
  fd.fd_flags = 0x1;  // bit rate switch
  EXPECT_EQ(FormatCandumpLog(kT, "can0", fd), "(1734250000.123456) can0 042##1ABCD");

  // Hand-written lines in candump's own words (candump -l, python-can's documentation).
  const auto written = testing::ParseCandumpLine("(1734250000.123456) can0 001#FFFFFFFFFFFFFFFC");
  ASSERT_TRUE(written.has_value());
  EXPECT_DOUBLE_EQ(written->time_s, 1734250000.123456);
  EXPECT_EQ(written->interface_name, "can0");
  EXPECT_EQ(written->frame, enter);
  const auto doc = testing::ParseCandumpLine("(0.0) vcan0 001#8d00100100820100");
  ASSERT_TRUE(doc.has_value());
  EXPECT_EQ(doc->frame, MakeFrame(1, {0x8D, 0x00, 0x10, 0x01, 0x00, 0x82, 0x01, 0x00}));
  // The screen format candump prints without -l is not this format; a direction flag after the
  // frame is (python-can 4 reads it as Message.is_rx), and nothing else there.
  EXPECT_FALSE(testing::ParseCandumpLine("can0  001   [8]  FF FF FF FF FF FF FF FC"));
  const auto flagged = testing::ParseCandumpLine("(1734250000.123456) can0 001#FC R");
  ASSERT_TRUE(flagged.has_value());
  EXPECT_EQ(flagged->direction, FrameDirection::kReceived);
  EXPECT_FALSE(testing::ParseCandumpLine("(1734250000.123456) can0 001#FC R T"));

  for (const CanFrame& f : {enter, MakeFrame(0x1ABCDE, {0x01}, true), rtr, error, fd}) {
    const auto back = testing::ParseCandumpLine(FormatCandumpLog(kT, "can0", f));
    ASSERT_TRUE(back.has_value()) << FormatCandumpLog(kT, "can0", f);
    EXPECT_EQ(back->frame, f) << FormatCandumpLog(kT, "can0", f);
  }
}

TEST(ErrorFrameTest, StateFollowsErrorClasses) {
  CanFrame busoff;
  busoff.id = kCanErrFlag | kCanErrBusOff;
  busoff.len = 8;
  EXPECT_EQ(NextBusState(BusState::kErrorActive, busoff), BusState::kBusOff);
  EXPECT_NE(DescribeErrorFrame(busoff).find("bus-off"), std::string::npos);
  CanFrame passive;
  passive.id = kCanErrFlag | kCanErrCrtl;
  passive.len = 8;
  passive.data[1] = kCanErrCrtlTxPassive;
  EXPECT_EQ(NextBusState(BusState::kErrorActive, passive), BusState::kErrorPassive);
  EXPECT_NE(DescribeErrorFrame(passive).find("tx error passive"), std::string::npos);
  CanFrame restarted;
  restarted.id = kCanErrFlag | kCanErrRestarted;
  EXPECT_EQ(NextBusState(BusState::kBusOff, restarted), BusState::kErrorActive);
}

TEST(MemoryBusTest, FramesCrossBetweenThreads) {
  auto [a, b] = MakeMemoryBusPair();
  std::thread echo([&, &b = b] {
    for (int i = 0; i < 3; ++i) {
      auto f = b->Receive(milliseconds(2000));
      if (!f) return;
      f->data[0] = static_cast<uint8_t>(f->data[0] + 1);
      b->Send(*f);
    }
  });
  for (uint8_t i = 0; i < 3; ++i) {
    ASSERT_TRUE(a->Send(MakeFrame(0x10 + i, {i})));
    const auto back = a->Receive(milliseconds(2000));
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(back->can_id(), 0x10u + i);
    EXPECT_EQ(back->data[0], i + 1);
  }
  echo.join();
  EXPECT_FALSE(a->Receive(milliseconds(1)).has_value());
  EXPECT_EQ(a->counters().frames_sent, 3u);
  EXPECT_EQ(a->counters().frames_received, 3u);
}

// Every frame sent and received through a LoggingBus lands in its log, in candump's log format,
// stamped with the wall-clock time.
TEST(LoggingBusTest, LogsEveryFrameSentAndReceived) {
  const std::filesystem::path path = std::filesystem::path(::testing::TempDir()) / "logging.log";
  auto log = CanLog::Create(path, 1 << 20, "vcan0");
  auto [a, b] = MakeMemoryBusPair();
  LoggingBus logged(std::move(a), *log);
  const auto before = std::chrono::system_clock::now();
  logged.Send(MakeFrame(3, {0x01, 0x02}));
  const auto got = b->Receive(milliseconds(100));
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->can_id(), 3u);
  b->Send(MakeFrame(0, {0x03}));
  EXPECT_TRUE(logged.Receive(milliseconds(100)).has_value());
  EXPECT_EQ(log->lines(), 2u);
  const testing::CandumpFile file = testing::ReadCandumpFile(path);
  EXPECT_TRUE(file.bad.empty()) << file.bad.front();
  ASSERT_EQ(file.lines.size(), 2u);
  EXPECT_EQ(file.lines[0].frame, MakeFrame(3, {0x01, 0x02}));
  EXPECT_EQ(file.lines[1].frame, MakeFrame(0, {0x03}));
  EXPECT_EQ(file.lines[0].interface_name, "vcan0");
  // Which way each went, as python-can's is_rx reads it.
  EXPECT_EQ(file.lines[0].direction, FrameDirection::kSent);
  EXPECT_EQ(file.lines[1].direction, FrameDirection::kReceived);
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("003#0102 T\n"), std::string::npos) << text;
  EXPECT_NE(text.find("000#03 R\n"), std::string::npos) << text;
  const double t0 = std::chrono::duration<double>(before.time_since_epoch()).count();
  EXPECT_GE(file.lines[0].time_s, t0 - 1e-6);
  EXPECT_LE(file.lines[1].time_s, t0 + 60.0);
  std::filesystem::remove(path);
}

// A frame log stays bounded: past its cap it starts afresh and keeps the older part as FILE.1,
// and a line is never split between the two.
TEST(LoggingBusTest, TheFrameLogIsBoundedAndKeepsTheNewestFrames) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "can_log_cap";
  std::filesystem::create_directories(dir);
  constexpr std::uint64_t kCap = 4096;
  auto log = CanLog::Create(dir / "can.log", kCap, "can0");
  constexpr int kFrames = 1000;  // about 45 kB of lines
  for (int i = 0; i < kFrames; ++i) {
    const CanFrame f = MakeFrame(1, {static_cast<uint8_t>(i >> 8), static_cast<uint8_t>(i)});
    log->Write(std::span(&f, 1), FrameDirection::kSent);
  }
  EXPECT_TRUE(log->error().empty()) << log->error();
  EXPECT_LE(std::filesystem::file_size(dir / "can.log"), kCap);
  EXPECT_LE(std::filesystem::file_size(dir / "can.log.1"), kCap);
  const testing::CandumpFile newest = testing::ReadCandumpFile(dir / "can.log");
  const testing::CandumpFile older = testing::ReadCandumpFile(dir / "can.log.1");
  EXPECT_TRUE(newest.bad.empty() && older.bad.empty());
  ASSERT_FALSE(newest.lines.empty());
  ASSERT_FALSE(older.lines.empty());
  auto index = [](const testing::CandumpLine& l) { return l.frame.data[0] << 8 | l.frame.data[1]; };
  EXPECT_EQ(index(newest.lines.back()), kFrames - 1);
  EXPECT_EQ(index(older.lines.back()) + 1, index(newest.lines.front()));
  std::filesystem::remove_all(dir);
}

TEST(UdpBusTest, FramesRoundTripOverLoopback) {
  testing::UdpPair pair = testing::MakeUdpPair();
  const CanFrame one = MakeFrame(0x001, {1, 2, 3, 4, 5, 6, 7, 8});
  ASSERT_TRUE(pair.a->Send(one));
  auto got = pair.b->Receive(milliseconds(1000));
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(*got, one);

  // A batch travels in one datagram and arrives in order.
  std::vector<CanFrame> batch;
  for (uint32_t i = 0; i < 5; ++i) {
    batch.push_back(MakeFrame(0x100 + i, {static_cast<uint8_t>(i)}, i % 2 == 1));
  }
  ASSERT_TRUE(pair.b->SendBatch(batch));
  for (const CanFrame& expected : batch) {
    got = pair.a->Receive(milliseconds(1000));
    ASSERT_TRUE(got.has_value());
    EXPECT_EQ(*got, expected);
  }
  EXPECT_FALSE(pair.a->Receive(milliseconds(5)).has_value());
  EXPECT_EQ(pair.b->counters().frames_sent, 5u);
  EXPECT_EQ(pair.a->counters().frames_received, 5u);
  EXPECT_EQ(pair.a->name(),
            "udp:" + std::to_string(pair.port_a) + "@127.0.0.1:" + std::to_string(pair.port_b));
}

// A raw UDP socket on 127.0.0.1 at `port` (0 = any), for injecting datagrams.
class RawUdp {
 public:
  explicit RawUdp(uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ok_ = fd_ >= 0 && ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0;
  }
  ~RawUdp() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool ok() const { return ok_; }
  void SendTo(uint16_t port, const std::vector<uint8_t>& bytes) {
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(port);
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
  }

 private:
  int fd_ = -1;
  bool ok_ = false;
};

// A UDP bus on a free loopback port whose peer port a raw socket holds: the raw socket plays the
// peer, sending whatever datagrams a test wants.
struct BusWithRawPeer {
  BusWithRawPeer() {
    for (int i = 0; i < 50 && !bus; ++i) {
      bus_port = testing::RandomPort();
      const uint16_t peer_port = testing::RandomPort();
      if (peer_port == bus_port) continue;
      peer = std::make_unique<RawUdp>(peer_port);
      if (!peer->ok()) continue;
      try {
        bus = OpenUdpBus(bus_port, "127.0.0.1", peer_port);
      } catch (const std::runtime_error&) {
      }
    }
  }
  std::unique_ptr<CanBus> bus;
  std::unique_ptr<RawUdp> peer;
  uint16_t bus_port = 0;
};

TEST(UdpBusTest, MalformedAndForeignDatagramsAreCountedAndDropped) {
  BusWithRawPeer rig;
  ASSERT_TRUE(rig.bus) << "no free port pair";
  CanBus* bus = rig.bus.get();
  RawUdp* peer = rig.peer.get();
  const uint16_t bus_port = rig.bus_port;

  const CanFrame good_frame = MakeFrame(0x005, {9, 8, 7});
  const std::vector<uint8_t> good = EncodeCannelloni(std::span(&good_frame, 1), 0);
  std::vector<uint8_t> wrong_version = good;
  wrong_version[0] = 3;
  std::vector<uint8_t> overcount = good;
  overcount[4] = 7;
  peer->SendTo(bus_port, {0x02, 0x00});   // short
  peer->SendTo(bus_port, wrong_version);  // wrong version
  peer->SendTo(bus_port, overcount);      // count larger than the payload
  RawUdp stranger(0);                     // right format, wrong sender
  stranger.SendTo(bus_port, good);
  peer->SendTo(bus_port, good);  // the only one to deliver

  const auto got = bus->Receive(milliseconds(1000));
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(*got, good_frame);
  EXPECT_FALSE(bus->Receive(milliseconds(20)).has_value());
  EXPECT_EQ(bus->counters().malformed_datagrams, 3u);
  EXPECT_EQ(bus->counters().foreign_datagrams, 1u);
  EXPECT_EQ(bus->counters().frames_received, 1u);
}

// Issue 4 of #24: a peer flooding the socket, with datagrams of 5,000 frames or with small junk,
// held a Receive (and so the control step) until the flood paused: the old drain read every
// datagram waiting, with no look at the deadline. Each Receive now ends within a bound of its
// deadline, the flood going on.
TEST(UdpBusTest, AFloodOfHugeOrJunkDatagramsCannotHoldAReceivePastItsDeadline) {
  BusWithRawPeer rig;
  ASSERT_TRUE(rig.bus) << "no free port pair";
  CanBus* bus = rig.bus.get();
  RawUdp* peer = rig.peer.get();
  const uint16_t bus_port = rig.bus_port;
  // 5,000 frames for no one (65 kB), and a byte that is no datagram at all.
  const std::vector<CanFrame> ignored(5000, MakeFrame(0x7F0, {1, 2, 3, 4, 5, 6, 7, 8}));
  const std::vector<uint8_t> huge = EncodeCannelloni(ignored, 0);
  ASSERT_LE(huge.size(), 65507u);
  const std::vector<uint8_t> junk{0xAB};
  constexpr auto kTimeout = milliseconds(5);
  constexpr auto kFlood = milliseconds(400);
  for (const auto* datagram : {&huge, &junk}) {
    SCOPED_TRACE(datagram == &huge ? "huge datagrams" : "junk datagrams");
    std::atomic<bool> flooding{true};
    std::thread flood([&] {
      const auto end = std::chrono::steady_clock::now() + kFlood;
      while (std::chrono::steady_clock::now() < end) peer->SendTo(bus_port, *datagram);
      flooding.store(false);
    });
    std::this_thread::sleep_for(milliseconds(20));
    double worst_late_ms = 0.0;
    int calls = 0;
    // Under SCHED_FIFO where allowed, as a control loop runs: the default scheduler of a loaded
    // machine would add its own delays to the bus's.
    testing::RunRealtime([&] {
      while (flooding.load() && calls < 40) {
        const auto t0 = std::chrono::steady_clock::now();
        bus->Receive(kTimeout);
        const double late_ms = std::chrono::duration<double, std::milli>(
                                   std::chrono::steady_clock::now() - t0 - kTimeout)
                                   .count();
        worst_late_ms = std::max(worst_late_ms, late_ms);
        ++calls;
      }
    });
    flood.join();
    while (bus->Receive(milliseconds(20))) {
    }
    std::printf("[flood] %zu-byte datagrams: %d receives of 5 ms, the latest %.2f ms late\n",
                datagram->size(), calls, worst_late_ms);
    EXPECT_GE(calls, 5);
    EXPECT_LE(worst_late_ms, 5.0);
  }
  EXPECT_GT(bus->counters().malformed_datagrams, 0u);
}

TEST(UdpBusTest, PortInUseIsARuntimeError) {
  testing::UdpPair pair = testing::MakeUdpPair();
  EXPECT_THROW(OpenUdpBus(pair.port_a, "127.0.0.1", pair.port_b), std::runtime_error);
}

bool KernelHasCan() {
  const int fd = ::socket(PF_CAN, SOCK_RAW, 1 /* CAN_RAW */);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

TEST(SocketCanTest, WithoutKernelCanTheErrorSaysSoAndNamesUdp) {
  if (KernelHasCan()) GTEST_SKIP() << "this kernel has CAN; the no-CAN message cannot be provoked";
  try {
    OpenBus("socketcan:can0");
    FAIL() << "expected runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no CAN support"), std::string::npos) << what;
    EXPECT_NE(what.find("udp:LOCAL_PORT@HOST:REMOTE_PORT"), std::string::npos) << what;
    EXPECT_NE(what.find("socketcan:can0"), std::string::npos) << what;
  }
}

TEST(SocketCanTest, RoundTripOnVcan) {
  if (!KernelHasCan()) GTEST_SKIP() << "this kernel has no CAN (socket(PF_CAN) fails)";
  // Creating vcan0 needs the vcan module and CAP_NET_ADMIN; skip when either is missing.
  if (std::system("ip link show vcan0 >/dev/null 2>&1") != 0 &&
      std::system("ip link add dev vcan0 type vcan >/dev/null 2>&1 && "
                  "ip link set up vcan0 >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "vcan0 cannot be created here (no vcan module or no CAP_NET_ADMIN)";
  }
  // Two sockets on one vcan: each sees the other's frames (not its own, CAN_RAW_RECV_OWN_MSGS off).
  auto tx = OpenBus("socketcan:vcan0");
  auto rx = OpenBus("socketcan:vcan0");
  const CanFrame f = MakeFrame(0x123, {0xDE, 0xAD, 0xBE, 0xEF});
  ASSERT_TRUE(tx->Send(f)) << tx->last_error();
  const auto got = rx->Receive(milliseconds(500));
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(*got, f);
}

}  // namespace
}  // namespace hw
