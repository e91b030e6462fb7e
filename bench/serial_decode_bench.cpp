// Decode cost per frame of SerialTactile's binary protocols (stages/serial): one frame's
// bytes per Feed, as a read() of a whole frame would deliver them. Counters: bytes per
// frame and allocations per frame once warm (must be 0). 64 × 64 is not measured: it
// exceeds the 1024-taxel cap of DecodedFrame/TactileFrame, and both decoders reject
// such a configuration (Check()).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <random>
#include <vector>

#include "bench/allocation_count.h"
#include "stages/serial/dsacon32m_decoder.h"
#include "stages/serial/framed_decoder.h"
#include "tests/stages/serial/dsacon32m_encoder.h"
#include "tests/stages/serial/framed_encoder.h"

namespace {

using vtp::serial::DecodedFrame;
using vtp::serial::FrameDecoder;

/// Feeds `frames` round-robin, one per iteration; fails the bench unless each decodes.
void Run(benchmark::State& state, FrameDecoder& d,
         const std::vector<std::vector<std::uint8_t>>& frames, std::uint64_t emitted_per_frame) {
  std::uint64_t emitted = 0;
  float sink = 0;
  const FrameDecoder::OnFrame on = [&](const DecodedFrame& f) {
    ++emitted;
    sink += f.values[0];
  };
  for (const auto& f : frames) d.Feed(f, on);  // warm up
  emitted = 0;
  const std::uint64_t allocs_before = AllocationCount();
  std::size_t i = 0;
  for (auto _ : state) {
    d.Feed(frames[i], on);
    i = (i + 1) % frames.size();
  }
  const std::uint64_t allocs = AllocationCount() - allocs_before;
  benchmark::DoNotOptimize(sink);
  if (emitted != static_cast<std::uint64_t>(state.iterations()) * emitted_per_frame ||
      d.counts().bad() != 0) {
    state.SkipWithError("frames lost");
  }
  state.counters["bytes_per_frame"] = static_cast<double>(frames[0].size());
  state.counters["allocs_per_frame"] =
      static_cast<double>(allocs) / static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations());
}

void BM_Dsacon32m(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const bool rle = state.range(1) != 0;
  vtp::serial::Dsacon32mConfig config;
  if (side > 0) config.matrices = {{side, side}};  // side 0: the SDH-2's six matrices
  std::vector<std::vector<std::uint8_t>> frames;
  for (unsigned k = 0; k < 16; ++k) {
    frames.push_back(vtp::serial::test::DsaconEncodeFrame(
        33 * k, rle,
        vtp::serial::test::DsaconTestTexels(static_cast<std::size_t>(config.TotalTexels()), k)));
  }
  vtp::serial::Dsacon32mDecoder d(config);
  Run(state, d, frames, config.matrices.size());
  state.SetLabel(side > 0
                     ? std::to_string(side) + "x" + std::to_string(side) + (rle ? " rle" : " plain")
                     : std::string("SDH-2 6 matrices") + (rle ? " rle" : " plain"));
}
BENCHMARK(BM_Dsacon32m)->ArgsProduct({{16, 32, 0}, {0, 1}});

void BM_FramedU16(benchmark::State& state) {
  const int side = static_cast<int>(state.range(0));
  const auto crc = static_cast<vtp::serial::FramedCrc>(state.range(1));
  vtp::serial::FramedLayout l;
  l.sync = {0xA5, 0x5A};
  l.sequence = vtp::serial::FramedInt::kU16;
  l.timestamp = vtp::serial::FramedInt::kU32;
  l.ticks_per_s = 1e6;
  l.rows = l.cols = side;
  l.sample = vtp::serial::FramedSample::kU16;
  l.crc = crc;
  std::mt19937 rng(3);
  std::vector<std::vector<std::uint8_t>> frames;
  for (unsigned k = 0; k < 16; ++k) {
    std::vector<double> samples(static_cast<std::size_t>(side * side));
    for (double& s : samples) s = rng() % 65536;
    frames.push_back(vtp::serial::test::FramedEncode(l, k, 1000 * k, samples));
  }
  vtp::serial::FramedDecoder d(l);
  Run(state, d, frames, 1);
  const char* crc_name = crc == vtp::serial::FramedCrc::kNone              ? "no crc"
                         : crc == vtp::serial::FramedCrc::kCrc16CcittFalse ? "crc16"
                                                                           : "crc32c";
  state.SetLabel(std::to_string(side) + "x" + std::to_string(side) + " u16 " + crc_name);
}
BENCHMARK(BM_FramedU16)->ArgsProduct({{16, 32}, {0, 1, 2}});

}  // namespace

BENCHMARK_MAIN();
