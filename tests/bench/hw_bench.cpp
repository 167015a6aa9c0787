// Speed of the hw codecs and the round trip of the transports (in-process and UDP on 127.0.0.1).
//
//   build-NAME/tests/hw_bench --benchmark_min_time=0.2

#include <random>
#include <stdexcept>
#include <vector>

#include <benchmark/benchmark.h>

#include "hw/can_bus.h"
#include "hw/cannelloni.h"
#include "hw/mit_protocol.h"
#include "hw/udp_bus.h"

namespace hw {
namespace {

void BM_PackCommand(benchmark::State& state) {
  const sim2d::MotorRanges model;
  hw::MitCommand c{0.3, -1.2, 0.0, 4.0, 1.1};
  for (auto _ : state) {
    c.v_rad_s += 1e-6;
    benchmark::DoNotOptimize(PackCommand(c, model));
  }
}
BENCHMARK(BM_PackCommand);

void BM_UnpackReply(benchmark::State& state) {
  const sim2d::MotorRanges model;
  const std::array<uint8_t, 8> wire{0x02, 0x8A, 0x3C, 0x66, 0x68, 0xE3, 0x28, 0x00};
  for (auto _ : state) benchmark::DoNotOptimize(UnpackReply(wire, model));
}
BENCHMARK(BM_UnpackReply);

// One control step's datagram: three commands.
void BM_CannelloniEncodeDecode3(benchmark::State& state) {
  std::vector<CanFrame> frames;
  for (uint32_t id = 1; id <= 3; ++id) frames.push_back(MakeFrame(id, {1, 2, 3, 4, 5, 6, 7, 8}));
  CannelloniPacket packet;
  std::string error;
  uint8_t seq = 0;
  for (auto _ : state) {
    const std::vector<uint8_t> wire = EncodeCannelloni(frames, seq++);
    benchmark::DoNotOptimize(DecodeCannelloni(wire, &packet, &error));
  }
}
BENCHMARK(BM_CannelloniEncodeDecode3);

// A frame there and back, both ends in this thread.
void RoundTrip(benchmark::State& state, CanBus& a, CanBus& b) {
  const CanFrame f = MakeFrame(1, {0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x07, 0xFF});
  const auto timeout = std::chrono::milliseconds(100);
  for (auto _ : state) {
    a.Send(f);
    const auto there = b.Receive(timeout);
    b.Send(*there);
    benchmark::DoNotOptimize(a.Receive(timeout));
  }
}

void BM_MemoryRoundTrip(benchmark::State& state) {
  auto [a, b] = MakeMemoryBusPair();
  RoundTrip(state, *a, *b);
}
BENCHMARK(BM_MemoryRoundTrip);

void BM_UdpLoopbackRoundTrip(benchmark::State& state) {
  std::mt19937_64 rng(std::random_device{}());
  std::uniform_int_distribution<int> port(20000, 60999);
  for (int attempt = 0; attempt < 50; ++attempt) {
    const auto pa = static_cast<uint16_t>(port(rng));
    const auto pb = static_cast<uint16_t>(port(rng));
    if (pa == pb) continue;
    try {
      auto a = OpenUdpBus(pa, "127.0.0.1", pb);
      auto b = OpenUdpBus(pb, "127.0.0.1", pa);
      RoundTrip(state, *a, *b);
      return;
    } catch (const std::runtime_error&) {
    }
  }
  state.SkipWithError("no free UDP port pair on 127.0.0.1");
}
BENCHMARK(BM_UdpLoopbackRoundTrip);

}  // namespace
}  // namespace hw
