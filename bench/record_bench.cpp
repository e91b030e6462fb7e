// Recording throughput: LogWriter (framing + CRC-32C + buffered write) against a plain
// fwrite of the same payload bytes and against the same bytes through LogWriter's own
// I/O path (1 MiB buffer, write(2)) without framing or CRC, for a full ContactSet (8 contacts, ~1
// KB) and TactileFrames (16×16, 32×32), both into the page cache (no fsync) so the comparison is
// the format's cost, not the disk's. Also the Record stage's graph-thread cost per
// message (serialize + copy into the ring; the writer thread does the file I/O). The
// summary prints MB/s, records/s and LogWriter/fwrite ratios.

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "record/log_writer.h"
#include "schemas/tactile_convert.h"
#include "stages/record/record.h"
#include "stages/tactile/tactile_frame.h"
#include "tests/testing/stage_harness.h"
#include "vtp/tactile.pb.h"

namespace vtp {
namespace {

constexpr std::uint64_t kRotateBytes = 64ull << 20;  // keep /tmp use bounded

std::string BenchPath(const char* what) {
  return "/tmp/vtp_record_bench_" + std::to_string(getpid()) + "_" + what;
}

ContactSet FullContactSet() {
  ContactSet s;
  s.sensor_id = 1;
  s.count = ContactSet::kMaxContacts;
  for (int k = 0; k < s.count; ++k) {
    auto& c = s.contacts[static_cast<std::size_t>(k)];
    c.id = k + 1;
    c.x_m = 0.001 * k + 1e-7;
    c.y_m = -0.002 * k - 3e-7;
    c.force_n = 0.37 + k;
    c.orientation_rad = 0.1 * k + 0.01;
    c.eccentricity = 0.3;
    c.area_m2 = 2.5e-5;
    c.peak_pressure_pa = 12345.6 + k;
    c.phi_rad = 0.01;
    c.taxels = 9 + k;
    c.shear_x_m = 1e-4;
    c.shear_y_m = -2e-4;
    c.velocity_x_m_s = 0.02;
    c.velocity_y_m_s = -0.01;
  }
  return s;
}

TactileFrame Frame(int n) {
  TactileFrame f;
  f.rows = n;
  f.cols = n;
  f.pitch_m = 0.005;
  for (int i = 0; i < n * n; ++i) f.values[static_cast<std::size_t>(i)] = 1000.5f + 0.37f * i;
  return f;
}

std::string Payload(int kind) {
  if (kind == 0) {
    v1::ContactSet m;
    ToProto(FullContactSet(), &m);
    m.mutable_header()->set_seq(123456);
    m.mutable_header()->set_stamp_ns(1'000'000'000);
    m.mutable_header()->set_source("left_slip.contacts");
    return m.SerializeAsString();
  }
  v1::TactileFrame m;
  ToProto(Frame(kind == 1 ? 16 : 32), &m);
  m.mutable_header()->set_seq(123456);
  m.mutable_header()->set_source("left_array.frames");
  return m.SerializeAsString();
}

const char* KindName(int kind) {
  return kind == 0 ? "ContactSet" : kind == 1 ? "TactileFrame16" : "TactileFrame32";
}

void SetCounters(benchmark::State& state, std::size_t bytes_per_record) {
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes_per_record));
  state.SetLabel(std::to_string(bytes_per_record) + " B payload");
}

void BM_LogWriter(benchmark::State& state) {
  const std::string payload = Payload(static_cast<int>(state.range(0)));
  const std::string path = BenchPath("log");
  const std::vector<record::ChannelInfo> channels = {{0, "s.p", "vtp.v1.X"}};
  const record::LogWriterOptions options{1 << 20, record::FsyncPolicy::kNever};
  auto w = std::make_unique<record::LogWriter>(path, "", channels, options);
  std::int64_t stamp = 0;
  for (auto _ : state) {
    w->Write(0, stamp++, payload);
    if (w->bytes_written() > kRotateBytes) {
      state.PauseTiming();
      w = std::make_unique<record::LogWriter>(path, "", channels, options);
      state.ResumeTiming();
    }
  }
  w->Close();
  std::remove(path.c_str());
  SetCounters(state, payload.size());
}

void BM_Fwrite(benchmark::State& state) {
  const std::string payload = Payload(static_cast<int>(state.range(0)));
  const std::string path = BenchPath("raw");
  std::FILE* f = std::fopen(path.c_str(), "wb");
  std::setvbuf(f, nullptr, _IOFBF, 1 << 20);  // the same 1 MiB buffer as LogWriter
  std::uint64_t written = 0;
  for (auto _ : state) {
    std::fwrite(payload.data(), 1, payload.size(), f);
    written += payload.size();
    if (written > kRotateBytes) {
      state.PauseTiming();
      std::fclose(f);
      f = std::fopen(path.c_str(), "wb");
      std::setvbuf(f, nullptr, _IOFBF, 1 << 20);
      written = 0;
      state.ResumeTiming();
    }
  }
  std::fclose(f);
  std::remove(path.c_str());
  SetCounters(state, payload.size());
}

// The same payload bytes through a 1 MiB user buffer and write(2): LogWriter's I/O
// path without framing or CRC.
void BM_BufferedWrite(benchmark::State& state) {
  const std::string payload = Payload(static_cast<int>(state.range(0)));
  const std::string path = BenchPath("buffered");
  std::FILE* f = std::fopen(path.c_str(), "wb");
  std::vector<char> buffer(1 << 20);
  std::size_t used = 0;
  std::uint64_t written = 0;
  for (auto _ : state) {
    const char* p = payload.data();
    std::size_t n = payload.size();
    while (n > 0) {
      const std::size_t take = std::min(n, buffer.size() - used);
      std::memcpy(buffer.data() + used, p, take);
      used += take;
      p += take;
      n -= take;
      if (used == buffer.size()) {
        benchmark::DoNotOptimize(::write(fileno(f), buffer.data(), used));
        written += used;
        used = 0;
      }
    }
    if (written > kRotateBytes) {
      state.PauseTiming();
      std::fclose(f);
      f = std::fopen(path.c_str(), "wb");
      written = 0;
      state.ResumeTiming();
    }
  }
  std::fclose(f);
  std::remove(path.c_str());
  SetCounters(state, payload.size());
}

// What the graph thread pays per ContactSet under `record:`: read, serialize, copy into
// the ring (the writer thread writes concurrently).
void BM_RecordStageGraphThread(benchmark::State& state) {
  RecordParams p;
  p.path = BenchPath("stage");
  p.streams = {"left_slip.contacts"};
  p.types = {"ContactSet"};
  p.fsync = "never";
  p.ring_bytes = 64 << 20;
  auto record = std::make_unique<Record>(p);
  auto h = std::make_unique<testing::StageHarness>(*record, 4096);
  const ContactSet s = FullContactSet();
  std::int64_t i = 0;
  for (auto _ : state) {
    h->Feed<ContactSet>("left_slip.contacts", s, i++);
    h->Process();
    if (record->bytes_written() > kRotateBytes) {
      state.PauseTiming();
      record->Stop();
      h.reset();
      record = std::make_unique<Record>(p);
      h = std::make_unique<testing::StageHarness>(*record, 4096);
      state.ResumeTiming();
    }
  }
  record->Stop();
  state.counters["stalls"] = static_cast<double>(record->stalls());
  state.counters["dropped"] = static_cast<double>(record->dropped());
  std::remove(p.path.c_str());
  SetCounters(state, Payload(0).size());
}

BENCHMARK(BM_LogWriter)->DenseRange(0, 2)->MinTime(0.5);
BENCHMARK(BM_Fwrite)->DenseRange(0, 2)->MinTime(0.5);
BENCHMARK(BM_BufferedWrite)->DenseRange(0, 2)->MinTime(0.5);
BENCHMARK(BM_RecordStageGraphThread)->MinTime(0.5);

/// Console output, then the LogWriter/fwrite ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      const auto bytes = r.counters.find("bytes_per_second");
      const auto items = r.counters.find("items_per_second");
      if (bytes != r.counters.end() && items != r.counters.end()) {
        const std::string name = r.benchmark_name();
        rates_[name.substr(0, name.find("/min_time"))] = {bytes->second.value, items->second.value};
      }
    }
  }
  void Summary() const {
    std::printf(
        "\nrecording throughput (page cache, no fsync), LogWriter vs fwrite of the same"
        " payloads:\n");
    for (int kind = 0; kind < 3; ++kind) {
      const auto log = rates_.find("BM_LogWriter/" + std::to_string(kind));
      const auto raw = rates_.find("BM_Fwrite/" + std::to_string(kind));
      const auto buffered = rates_.find("BM_BufferedWrite/" + std::to_string(kind));
      if (log == rates_.end() || raw == rates_.end() || buffered == rates_.end()) continue;
      std::printf(
          "  %-15s LogWriter %6.0f MB/s %9.0f rec/s | fwrite %6.0f MB/s, ratio %.2f | "
          "buffered write(2) %6.0f MB/s, ratio %.2f\n",
          KindName(kind), log->second.first / 1e6, log->second.second, raw->second.first / 1e6,
          log->second.first / raw->second.first, buffered->second.first / 1e6,
          log->second.first / buffered->second.first);
    }
    const auto stage = rates_.find("BM_RecordStageGraphThread");
    if (stage != rates_.end()) {
      std::printf("  Record stage, graph thread, ContactSet: %.0f rec/s (%.0f ns per record)\n",
                  stage->second.second, 1e9 / stage->second.second);
    }
  }

 private:
  std::map<std::string, std::pair<double, double>> rates_;
};

}  // namespace
}  // namespace vtp

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  vtp::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.Summary();
  benchmark::Shutdown();
  return 0;
}
