// The soak: the two-finger tactile chain at 2 × 1.9 kHz, real time, for a given time
// (default 30 min), publishing both fingers' twists over DDS (shared memory, read back in
// this process by a reader per topic) and recording both fingers' contact sets and twists
// to a .vtlog. At the end it checks what must hold however long the run:
//   - no message dropped on a `block` edge;
//   - resident memory flat after the warm-up: the least-squares slope of RSS (sampled
//     every second) over the samples after --warmup-seconds, printed in KiB/min, within
//     --max-rss-slope-kib-per-min when that is given;
//   - every recorded record readable: as many records in the file as the Record stage
//     wrote, each a valid message of its stream's type, no damaged span;
//   - twists reached the DDS readers, and no stage failed.
// Exit 0 when all hold, 1 otherwise (each failed check printed). Not part of `make
// bench`; `soak_60s` (ctest label "soak") runs it for 60 s.
//
// With --view the graph also serves the live view (bench/soak_view.h) to one
// ws_drain_client for the whole run; its received messages and the view's drops are
// printed, and the client must have received messages.
//
//   soak [--seconds S] [--warmup-seconds W] [--max-rss-slope-kib-per-min K] [--keep DIR]
//        [--view] [--drain-client PATH]

#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <memory>
#include <span>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/soak_view.h"
#include "dds/bytes_reader.h"
#include "dds/participant_cache.h"
#include "dds/qos_profile.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "record/log_reader.h"
#include "stages/builtin_catalog.h"
#include "stages/record/record.h"
#include "wire/wire_type.h"

namespace vtp::bench {
namespace {

struct SoakOptions {
  double seconds = 1800;
  double warmup_seconds = 60;
  double max_rss_slope_kib_per_min = -1;  // < 0: report only
  std::string keep_dir;                   // "" : a temp folder, removed at the end
  bool view = false;                      // serve the live view to a drain client
  std::string drain_client = SOAK_DRAIN_CLIENT;
};

constexpr const char* kFingers[] = {"left", "right"};

std::string TwistTopic(const std::string& finger) {
  return "vtp_soak/" + std::to_string(::getpid()) + "/" + finger + "/twist";
}

// tactile_16x16.yaml's array and calibration, per finger, into a TactileServo whose twist
// is published; contacts and twists recorded. Every edge of the chain is `block`.
std::string SoakGraphYaml(const std::string& log_path, int domain, bool view) {
  std::ostringstream y;
  y << "name: soak\nclock: realtime\ngroups:\n  left: {wait: park}\n  right: {wait: park}\n"
    << "stages:\n";
  for (const std::string f : kFingers) {
    y << "  " << f << "_array:\n    kind: TactileSim\n    group: " << f
      << "\n    params: {rows: 16, cols: 16, pitch_m: 0.005, rate_hz: 1900, seed: "
      << (f == "left" ? 1 : 2)
      << ", indenter: sphere, peak_force_n: 1.2, motion: stick_slip, ramp_s: 0.2, onset_s: "
         "0.5, speed_m_s: 0.02, distance_m: 0.02, coupling_ratio: 0.03}\n"
      << "  " << f << "_calib:\n    kind: TaxelCalibration\n    group: " << f
      << "\n    params: {gain_pa_per_count: 10, tare_frames: 10, drift_tau_s: 5, "
         "crosstalk_ratio: 0.03}\n"
      << "  " << f << "_contacts:\n    kind: ContactFeatures\n    group: " << f
      << "\n    params: {threshold_pa: 150, noise_frames: 100, noise_k: 6, "
         "hysteresis_ratio: 0.5, connectivity: 8}\n"
      << "  " << f << "_servo:\n    kind: TactileServo\n    group: " << f
      << "\n    params: {set_force_n: 0.8, set_x_m: 0.0375, set_y_m: 0.0375, sensor_frame: " << f
      << "_sensor}\n";
  }
  y << "connections:\n";
  for (const std::string f : kFingers) {
    y << "  - {from: " << f << "_array.frames, to: " << f
      << "_calib.raw, capacity: 64, overflow: block}\n"
      << "  - {from: " << f << "_calib.frames, to: " << f
      << "_contacts.frames, capacity: 64, overflow: block}\n"
      << "  - {from: " << f << "_contacts.contacts, to: " << f
      << "_servo.contacts, capacity: 64, overflow: block}\n";
  }
  y << "publish:\n";
  for (const std::string f : kFingers) {
    y << "  - {from: " << f << "_servo.twist, topic: " << TwistTopic(f)
      << ", qos: sensor, transport: shm, domain: " << domain << ", group: " << f
      << ", capacity: 64, overflow: block}\n";
  }
  y << "record:\n  path: " << log_path
    << "\n  streams: [left_contacts.contacts, right_contacts.contacts, left_servo.twist, "
       "right_servo.twist]\n";
  if (view) y << SoakViewSection();
  return y.str();
}

std::uint64_t ResidentBytes() {
  std::ifstream statm("/proc/self/statm");
  std::uint64_t size = 0, resident = 0;
  statm >> size >> resident;
  return resident * static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE));
}

/// User + system CPU seconds of `who` (RUSAGE_SELF, or RUSAGE_CHILDREN once waited for).
double CpuSeconds(int who) {
  rusage u{};
  ::getrusage(who, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
}

struct RssSample {
  double t_s;
  double bytes;
};

/// Least-squares slope of the samples at t >= from_s, in KiB per minute (0 if < 2).
double SlopeKibPerMin(const std::vector<RssSample>& samples, double from_s) {
  double n = 0, st = 0, sb = 0, stt = 0, stb = 0;
  for (const RssSample& s : samples) {
    if (s.t_s < from_s) continue;
    n += 1;
    st += s.t_s;
    sb += s.bytes;
    stt += s.t_s * s.t_s;
    stb += s.t_s * s.bytes;
  }
  const double denominator = n * stt - st * st;
  if (n < 2 || denominator <= 0) return 0;
  return (n * stb - st * sb) / denominator * 60.0 / 1024.0;
}

struct ReadBack {
  std::uint64_t records = 0;
  std::uint64_t invalid = 0;
  std::size_t damaged_spans = 0;
};

ReadBack ReadEveryRecord(const std::string& path) {
  ReadBack r;
  const std::unique_ptr<record::LogReader> reader = record::LogReader::Open(path);
  std::vector<const io::WireType*> types;
  for (const record::ChannelInfo& c : reader->header().channels) {
    if (c.id >= types.size()) types.resize(c.id + 1u, nullptr);
    types[c.id] = io::FindWireTypeByWireName(c.type);
  }
  record::LogRecord rec;
  while (reader->Next(rec)) {
    ++r.records;
    const io::WireType* type = rec.channel < types.size() ? types[rec.channel] : nullptr;
    if (type == nullptr || !type->Validate(rec.payload)) ++r.invalid;
  }
  r.damaged_spans = reader->damage().size();
  return r;
}

int Fail(const char* what) {
  std::printf("soak: FAILED: %s\n", what);
  return 1;
}

int RunSoak(const SoakOptions& o) {
  namespace fs = std::filesystem;
  const std::string dir =
      o.keep_dir.empty()
          ? (fs::temp_directory_path() / ("vtp_soak_" + std::to_string(::getpid()))).string()
          : o.keep_dir;
  const std::string log = dir + "/soak.vtlog";
  const int domain = 1 + ::getpid() % 230;
  dds::SetIntraprocessDelivery(false);  // the twists cross shared memory to the readers

  std::unique_ptr<Graph> graph =
      Graph::FromText(SoakGraphYaml(log, domain, o.view), "soak.yaml", BuiltinCatalog());
  std::unique_ptr<SoakViewClient> view_client;
  if (o.view) view_client = std::make_unique<SoakViewClient>(*graph, o.drain_client, log + ".view");
  std::shared_ptr<dds::Participant> participant =
      dds::SharedParticipant({.domain_id = domain, .transport = dds::Transport::kShm});
  std::atomic<std::uint64_t> received{0};
  std::vector<std::unique_ptr<dds::BytesReader>> readers;
  for (const std::string f : kFingers) {
    readers.push_back(std::make_unique<dds::BytesReader>(
        *participant, TwistTopic(f), io::FindWireType("Twist")->dds_type_name(),
        dds::QosProfileByName("sensor", 64),
        [&received](std::span<const std::uint8_t>, const dds::SampleMeta&) {
          received.fetch_add(1, std::memory_order_relaxed);
        }));
  }

  RunOptions run;
  run.duration_s = o.seconds;
  Executor executor(*graph, run);
  executor.Start();
  int failed = 0;
  if (view_client && !view_client->Launch(o.seconds))
    failed += Fail("the view client did not start");
  std::vector<RssSample> rss;
  const auto t0 = std::chrono::steady_clock::now();
  auto next = t0;
  while (!executor.finished()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= next) {
      rss.push_back(
          {std::chrono::duration<double>(now - t0).count(), static_cast<double>(ResidentBytes())});
      next += std::chrono::seconds(1);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  executor.Join();
  readers.clear();
  if (view_client && !view_client->Finish(*graph))
    failed += Fail("the view client received nothing");

  if (const auto failure = executor.failure()) {
    std::printf("soak: stage %s failed: %s\n", failure->stage.c_str(), failure->message.c_str());
    failed += Fail("a stage failed");
  }
  std::uint64_t block_drops = 0, other_drops = 0, late = 0;
  for (const auto& e : graph->edges()) {
    const std::uint64_t d = e->metrics().dropped_oldest.Get() + e->metrics().dropped_newest.Get();
    (e->overflow() == Overflow::kBlock ? block_drops : other_drops) += d;
  }
  for (const std::string f : kFingers) {
    const Stage& array = *graph->FindStage(f + "_array");
    late += array.metrics().late_frames.Get();
    std::printf("soak: %s: %llu frames (%.1f Hz), %llu twists published\n", f.c_str(),
                static_cast<unsigned long long>(array.metrics().processed.Get()),
                static_cast<double>(array.metrics().processed.Get()) / o.seconds,
                static_cast<unsigned long long>(
                    graph->FindStage("publish:" + TwistTopic(f))->metrics().processed.Get()));
  }
  const auto& record = static_cast<const Record&>(*graph->FindStage("record"));
  const ReadBack back = ReadEveryRecord(log);
  const double slope = SlopeKibPerMin(rss, o.warmup_seconds);
  std::printf("soak: %.0f s; twists received over DDS %llu; late frames %llu\n", o.seconds,
              static_cast<unsigned long long>(received.load()),
              static_cast<unsigned long long>(late));
  std::printf("soak: drops on block edges %llu, on other edges %llu\n",
              static_cast<unsigned long long>(block_drops),
              static_cast<unsigned long long>(other_drops));
  std::printf(
      "soak: recorded %llu records (%llu bytes, %llu dropped, %llu stalls); read back %llu, "
      "%llu invalid, %zu damaged spans\n",
      static_cast<unsigned long long>(record.records_written()),
      static_cast<unsigned long long>(record.bytes_written()),
      static_cast<unsigned long long>(record.dropped()),
      static_cast<unsigned long long>(record.stalls()),
      static_cast<unsigned long long>(back.records), static_cast<unsigned long long>(back.invalid),
      back.damaged_spans);
  std::printf(
      "soak: RSS %.1f MiB at %.0f s, %.1f MiB at the end; slope after %.0f s: %+.1f KiB/min "
      "(%zu samples)\n",
      rss.empty() ? 0.0 : rss.front().bytes / 1048576.0, rss.empty() ? 0.0 : rss.front().t_s,
      rss.empty() ? 0.0 : rss.back().bytes / 1048576.0, o.warmup_seconds, slope, rss.size());
  const double wall_s = rss.empty() ? o.seconds : rss.back().t_s + 1;
  std::printf("soak: CPU %.2f cores (user+sys over %.0f s of wall time), view client %.2f\n",
              CpuSeconds(RUSAGE_SELF) / wall_s, wall_s, CpuSeconds(RUSAGE_CHILDREN) / wall_s);
  if (block_drops != 0) failed += Fail("messages dropped on block edges");
  if (received.load() == 0) failed += Fail("no twist reached the DDS readers");
  if (record.records_written() == 0 || back.records != record.records_written() ||
      back.invalid != 0 || back.damaged_spans != 0) {
    failed += Fail("the recording does not read back whole");
  }
  if (o.max_rss_slope_kib_per_min >= 0 && slope > o.max_rss_slope_kib_per_min) {
    failed += Fail("resident memory grows after the warm-up");
  }
  if (o.keep_dir.empty()) fs::remove_all(dir);
  return failed == 0 ? 0 : 1;
}

}  // namespace
}  // namespace vtp::bench

int main(int argc, char** argv) {
  vtp::bench::SoakOptions o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--seconds" && has_value) {
      o.seconds = std::atof(argv[++i]);
    } else if (a == "--warmup-seconds" && has_value) {
      o.warmup_seconds = std::atof(argv[++i]);
    } else if (a == "--max-rss-slope-kib-per-min" && has_value) {
      o.max_rss_slope_kib_per_min = std::atof(argv[++i]);
    } else if (a == "--keep" && has_value) {
      o.keep_dir = argv[++i];
    } else if (a == "--view") {
      o.view = true;
    } else if (a == "--drain-client" && has_value) {
      o.drain_client = argv[++i];
    } else {
      std::fprintf(stderr,
                   "usage: soak [--seconds S (1800)] [--warmup-seconds W (60)] "
                   "[--max-rss-slope-kib-per-min K] [--keep DIR] [--view] [--drain-client PATH]\n");
      return 2;
    }
  }
  if (!(o.seconds > 0) || !(o.warmup_seconds >= 0) || o.warmup_seconds >= o.seconds) {
    std::fprintf(stderr, "soak: --seconds must be > 0 and above --warmup-seconds\n");
    return 2;
  }
  try {
    return vtp::bench::RunSoak(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "soak: %s\n", e.what());
    return 1;
  }
}
