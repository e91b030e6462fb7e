/// @file
/// The whole visuo-tactile chain, vtpipe against tbb::flow::graph, in one process.
///
/// Two 16×16 tactile arrays at 1.9 kHz and a 30 Hz camera → TaxelCalibration →
/// ContactFeatures → TactileServo and VisualServo → TwistFusion → DdsPublish (Fast DDS,
/// shared memory, no subscriber), one chain per finger. vtpipe runs it as a graph file
/// (pipeline_bench_vtpipe.cpp); the TBB variant wires the same algorithms with
/// tbb::flow nodes (pipeline_bench_tbb.cpp). Inputs are pre-rendered and replayed by both
/// (pipeline_bench_inputs.cpp; the render costs are printed): TactileSim frames, and
/// object poses from CameraSim → MarkerPose.
///
/// - Paced: both arrays at 1.9 kHz, the camera at 30 Hz, for --paced_seconds (8);
///   latency = end of the DDS write − the tactile frame's origin_ns, per finger.
/// - FreeRunning: the tactile sources as fast as the chain takes them (the camera stays
///   at 30 Hz, holding one pose), --free_frames (40000) per finger, --free_rounds (3)
///   alternating rounds, the best kept; frames/s through the publish.
///   Origins are virtual (k / 1.9 kHz) so that both variants compute the same twists:
///   the run fails unless both publish the same number of twists per finger and the
///   same last twist.
/// - Direct: one finger's algorithms in a plain loop, each step timed: the work per frame;
///   then the same loop untimed, from a fresh start as the variants run (the calibrator is
///   built on the first frame, in their timed span too), one finger in one thread and both
///   fingers at once in two threads (the overhead goal's baseline: the cores' contention
///   is the algorithms' cost, not the framework's).
///
/// - Scaling: the tactile chain of 1–8 arrays of 8×8–32×32 taxels (--fingers, --taxels;
///   pipeline_bench_scaling.cpp), throughput per core and CPU per frame.
///
/// After the runs, a table with the ratios and the goals (p99 ≤ 50 µs paced; p50 ≤ 20 µs
/// from the sampling slot; the framework's overhead per frame, CPU per frame − Direct of
/// both fingers at once (two threads, from a fresh start, as the variants run), at most 1/4
/// of TBB's; 8 arrays' CPU per frame within 15 % of one array's). The machine has 2 shared
/// cores: absolute numbers move between runs, the side-by-side ratios much less.

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/pipeline_bench_common.h"
#include "bench/pipeline_bench_direct.h"
#include "bench/pipeline_bench_finger.h"
#include "bench/pipeline_bench_scaling.h"
#include "bench/pipeline_bench_tbb.h"
#include "bench/pipeline_bench_vtpipe.h"

namespace vtp::bench {
namespace {

struct Options {
  double paced_seconds = 6;
  std::int64_t free_frames = 40'000;
  int free_rounds = 3;
  bool print_graph = false;
  ScalingOptions scaling;
};
Options g_options;
int g_dds_domain = 0;
std::map<std::string, RunResult> g_results;

const LatencySummary& WorseFinger(const RunResult& r, std::uint64_t LatencySummary::*field) {
  return r.finger_latency[0].*field >= r.finger_latency[1].*field ? r.finger_latency[0]
                                                                  : r.finger_latency[1];
}

void SetCounters(benchmark::State& state, const RunResult& r, bool paced) {
  state.SetIterationTime(static_cast<double>(r.wall_ns) * 1e-9);
  state.counters["twists"] = static_cast<double>(r.twists[0] + r.twists[1]);
  state.counters["cores"] = static_cast<double>(r.cpu_ns) / static_cast<double>(r.wall_ns);
  if (paced) {
    state.counters["p50_us"] = WorseFinger(r, &LatencySummary::p50_ns).p50_ns * 1e-3;
    state.counters["p99_us"] = WorseFinger(r, &LatencySummary::p99_ns).p99_ns * 1e-3;
    state.counters["p999_us"] = WorseFinger(r, &LatencySummary::p999_ns).p999_ns * 1e-3;
    state.counters["max_us"] = WorseFinger(r, &LatencySummary::max_ns).max_ns * 1e-3;
    state.counters["late"] = static_cast<double>(r.late_frames);
    state.counters["refused"] = static_cast<double>(r.refused_frames);
  } else {
    state.counters["frames_per_s"] = r.frames_per_s();
    state.counters["cpu_ns_per_frame"] = r.cpu_ns_per_frame();
  }
}

bool SameOutputs(const RunResult& a, const RunResult& b, std::int64_t frames, bool print);

/// The free-running runs' first result, which every later one must equal.
std::optional<RunResult> g_reference;
bool g_outputs_differ = false;

/// Paced runs are stored under `variant`; free-running ones keep the best throughput of
/// the rounds, each round's outputs checked against the first.
void BM_Run(benchmark::State& state, std::string variant, bool tbb, bool paced, Origin origin) {
  const RunSpec spec{
      .paced = paced,
      .origin = origin,
      .frames_per_finger =
          paced ? std::llround(g_options.paced_seconds * kTactileRateHz) : g_options.free_frames,
      .dds_domain = g_dds_domain};
  if (g_options.print_graph && !tbb) std::printf("%s\n", VtpipeGraphYaml(spec).c_str());
  for (auto _ : state) {
    const RunResult r = tbb ? RunTbb(spec) : RunVtpipe(spec);
    if (!r.error.empty()) {
      state.SkipWithError(r.error.c_str());
      break;
    }
    SetCounters(state, r, paced);
    if (!paced) {
      if (!g_reference) g_reference = r;
      if (!SameOutputs(*g_reference, r, spec.frames_per_finger, /*print=*/false)) {
        std::printf("%s differs from the first free-running run (first, then this one):\n",
                    variant.c_str());
        SameOutputs(*g_reference, *g_reference, spec.frames_per_finger, /*print=*/true);
        SameOutputs(r, r, spec.frames_per_finger, /*print=*/true);
        g_outputs_differ = true;
        state.SkipWithError("outputs differ from the first free-running run");
      }
    }
    const auto best = g_results.find(variant);
    if (paced || best == g_results.end() || r.frames_per_s() > best->second.frames_per_s()) {
      g_results[variant] = r;
    }
  }
}

StepCosts g_direct;

void BM_Direct(benchmark::State& state) {
  for (auto _ : state) {
    StepCosts c = MeasureStepCosts(g_options.free_frames, g_dds_domain);
    // Best of the rounds, as the variants' (their fastest round is kept).
    for (int round = 0; round < g_options.free_rounds; ++round) {
      const double ns = MeasureBothFingersUntimed(g_options.free_frames, g_dds_domain);
      if (round == 0 || ns < c.both_fingers_untimed_ns) c.both_fingers_untimed_ns = ns;
    }
    g_direct = c;
    state.SetIterationTime(c.total_ns * static_cast<double>(c.frames) * 1e-9);
    for (int s = 0; s < StepCosts::kSteps; ++s) {
      state.counters[std::string(StepCosts::kNames[static_cast<std::size_t>(s)]) + "_ns"] =
          c.mean_ns[static_cast<std::size_t>(s)];
    }
    state.counters["frame_ns"] = c.total_ns;
  }
}

double Ratio(double a, double b) { return b > 0 ? a / b : 0.0; }

/// Both variants computed the same: counts per finger, and the last twist bit for bit
/// (the same algorithms on the same inputs in the same order); `print` shows both.
bool SameOutputs(const RunResult& a, const RunResult& b, std::int64_t frames, bool print) {
  bool same = true;
  for (int f = 0; f < kFingers; ++f) {
    const auto i = static_cast<std::size_t>(f);
    const Twist& x = a.last_twist[i];
    const Twist& y = b.last_twist[i];
    const double diff = std::max((x.linear_m_s - y.linear_m_s).cwiseAbs().maxCoeff(),
                                 (x.angular_rad_s - y.angular_rad_s).cwiseAbs().maxCoeff());
    if (print) {
      std::printf(
          "  %-5s twists vtpipe %llu, tbb %llu (of %lld frames); last twist |diff| %.3g; "
          "v = [%.6g %.6g %.6g] m/s, w = [%.6g %.6g %.6g] rad/s\n",
          FingerName(f), static_cast<unsigned long long>(a.twists[i]),
          static_cast<unsigned long long>(b.twists[i]), static_cast<long long>(frames), diff,
          x.linear_m_s.x(), x.linear_m_s.y(), x.linear_m_s.z(), x.angular_rad_s.x(),
          x.angular_rad_s.y(), x.angular_rad_s.z());
    }
    same = same && a.twists[i] == b.twists[i] && a.twists[i] > 0 && diff == 0.0;
  }
  return same;
}

/// The paced runs of one origin definition side by side; 1 when their counts differ.
int PrintPaced(const char* title, const RunResult& v, const RunResult& t) {
  const RunResult* vp = &v;
  const RunResult* tp = &t;
  int status = 0;
  std::printf("\n%s\n", title);
  std::printf("%-8s %-6s %9s %9s %9s %9s %7s %7s %6s\n", "variant", "finger", "p50", "p99", "p99.9",
              "max", "late", "refused", "cores");
  for (const auto& [label, r] : {std::pair{"vtpipe", vp}, std::pair{"tbb", tp}}) {
    for (int f = 0; f < kFingers; ++f) {
      const LatencySummary& s = r->finger_latency[static_cast<std::size_t>(f)];
      std::printf("%-8s %-6s %9.1f %9.1f %9.1f %9.1f %7llu %7llu %6.2f\n", label, FingerName(f),
                  s.p50_ns * 1e-3, s.p99_ns * 1e-3, s.p999_ns * 1e-3, s.max_ns * 1e-3,
                  static_cast<unsigned long long>(r->late_frames),
                  static_cast<unsigned long long>(r->refused_frames),
                  static_cast<double>(r->cpu_ns) / static_cast<double>(r->wall_ns));
    }
  }
  const double v99 = WorseFinger(*vp, &LatencySummary::p99_ns).p99_ns;
  const double t99 = WorseFinger(*tp, &LatencySummary::p99_ns).p99_ns;
  std::printf("ratio vtpipe/tbb (worse finger): p50 %.2f, p99 %.2f, p99.9 %.2f\n",
              Ratio(WorseFinger(*vp, &LatencySummary::p50_ns).p50_ns,
                    WorseFinger(*tp, &LatencySummary::p50_ns).p50_ns),
              Ratio(v99, t99),
              Ratio(WorseFinger(*vp, &LatencySummary::p999_ns).p999_ns,
                    WorseFinger(*tp, &LatencySummary::p999_ns).p999_ns));
  std::printf("goal p99 <= 50 µs: vtpipe %.1f µs -> %s\n", v99 * 1e-3,
              v99 <= 50'000 ? "met" : "NOT met");
  if (tp->refused_frames > 0) {
    std::printf("tbb refused %llu frames (its graph was %d frames behind): counts not compared\n",
                static_cast<unsigned long long>(tp->refused_frames), kCapacity);
  } else if (vp->twists != tp->twists) {
    std::printf("ERROR: the paced runs published different numbers of twists\n");
    status = 1;
  }
  return status;
}

int PrintSummary(const Inputs& in) {
  const auto find = [](const char* name) -> const RunResult* {
    const auto it = g_results.find(name);
    return it == g_results.end() ? nullptr : &it->second;
  };
  int status = 0;
  std::printf(
      "\nInputs replayed: TactileSim %.1f µs/frame (x2 arrays at 1.9 kHz = %.0f %% of a "
      "core), CameraSim+MarkerPose %.1f ms/frame (30 Hz = %.0f %% of a core)\n",
      in.tactile_render_ns * 1e-3, in.tactile_render_ns * 2 * kTactileRateHz * 1e-7,
      in.camera_render_ns * 1e-6, in.camera_render_ns * kCameraRateHz * 1e-7);
  for (const auto& [name, title] :
       {std::pair{"Paced",
                  "Paced, 2 x 1.9 kHz + 30 Hz: origin_ns (when the source emits the frame) "
                  "-> DDS write done (µs)"},
        std::pair{"PacedFromSlot",
                  "Paced, latency from the frame's sampling slot (a late "
                  "source's delay included) -> DDS write done (µs)"}}) {
    const RunResult* vp = find((std::string(name) + "/vtpipe").c_str());
    const RunResult* tp = find((std::string(name) + "/tbb").c_str());
    if (vp && tp) status |= PrintPaced(title, *vp, *tp);
    if (vp && std::string_view(name) == "PacedFromSlot") {
      const double p50 = WorseFinger(*vp, &LatencySummary::p50_ns).p50_ns;
      std::printf("goal p50 <= 20 µs from the sampling slot: vtpipe %.1f µs -> %s\n", p50 * 1e-3,
                  p50 <= 20'000 ? "met" : "NOT met");
    }
  }
  const RunResult* vf = find("FreeRunning/vtpipe");
  const RunResult* tf = find("FreeRunning/tbb");
  if (vf && tf) {
    const double ratio = Ratio(vf->frames_per_s(), tf->frames_per_s());
    std::printf(
        "\nFree-running, %lld frames per finger, both fingers through the publish "
        "(best of %d rounds each)\n",
        static_cast<long long>(g_options.free_frames), g_options.free_rounds);
    std::printf(
        "  vtpipe %.0f frames/s (%.2f cores), tbb %.0f frames/s (%.2f cores), "
        "ratio vtpipe/tbb %.2f\n",
        vf->frames_per_s(), static_cast<double>(vf->cpu_ns) / static_cast<double>(vf->wall_ns),
        tf->frames_per_s(), static_cast<double>(tf->cpu_ns) / static_cast<double>(tf->wall_ns),
        ratio);
    std::printf(
        "  CPU per frame (all threads): vtpipe %.0f ns, tbb %.0f ns, ratio tbb/vtpipe %.2f\n",
        vf->cpu_ns_per_frame(), tf->cpu_ns_per_frame(),
        Ratio(tf->cpu_ns_per_frame(), vf->cpu_ns_per_frame()));
    if (g_direct.frames > 0) {
      // The framework's cost: CPU per frame beyond the algorithms' own work (Direct) done the
      // way the variants do it, both fingers at once on the two cores, from a fresh start.
      const double both = g_direct.both_fingers_untimed_ns;
      const double v_over = vf->cpu_ns_per_frame() - both;
      const double t_over = tf->cpu_ns_per_frame() - both;
      std::printf(
          "  framework overhead per frame (CPU per frame - Direct of both fingers at once, one "
          "thread each, %.0f ns): vtpipe %.0f ns, tbb %.0f ns, ratio vtpipe/tbb %.2f\n",
          both, v_over, t_over, Ratio(v_over, t_over));
      const double one = g_direct.untimed_total_ns;
      std::printf(
          "  (against Direct of one finger in one thread, %.0f ns: vtpipe %.0f ns, tbb %.0f ns, "
          "ratio %.2f)\n",
          one, vf->cpu_ns_per_frame() - one, tf->cpu_ns_per_frame() - one,
          Ratio(vf->cpu_ns_per_frame() - one, tf->cpu_ns_per_frame() - one));
      std::printf("goal overhead <= 1/4 of tbb's: %.2f -> %s\n", Ratio(v_over, t_over),
                  v_over <= 0.25 * t_over ? "met" : "NOT met");
    }
    std::printf("outputs:\n");
    if (!SameOutputs(*vf, *tf, g_options.free_frames, /*print=*/true) || g_outputs_differ) {
      std::printf("ERROR: the variants' outputs differ\n");
      status = 1;
    }
  }
  if (vf != nullptr && g_direct.frames > 0) {
    std::printf(
        "\nWhere a frame's time goes (left finger, mean ns): the algorithms alone in one "
        "thread, and vtpipe's Process() times, free-running and paced (a paced frame finds "
        "cold caches: its thread parked in between)\n");
    for (int s = 0; s < StepCosts::kSteps; ++s) {
      std::printf("  direct %-14s %8.0f\n", StepCosts::kNames[static_cast<std::size_t>(s)],
                  g_direct.mean_ns[static_cast<std::size_t>(s)]);
    }
    std::printf("  direct %-14s %8.0f  (one core: %.0f frames/s; two: %.0f)\n", "total",
                g_direct.total_ns, 1e9 / g_direct.total_ns, 2e9 / g_direct.total_ns);
    std::printf(
        "  direct %-14s %8.0f  (the same loop without the clock reads between steps, thread CPU "
        "time)\n",
        "untimed", g_direct.untimed_total_ns);
    std::printf(
        "  direct %-14s %8.0f  (of the untimed loop: the calibrator is built at the first "
        "frame, in the variants' timed span too)\n",
        "first frame", g_direct.first_frame_ns);
    std::printf(
        "  direct %-14s %8.0f  (both fingers' untimed loops at once, one thread each, best of "
        "%d)\n",
        "both fingers", g_direct.both_fingers_untimed_ns, g_options.free_rounds);
    const RunResult* paced = find("Paced/vtpipe");
    std::printf("  %-33s %8s %8s\n", "vtpipe stage", "free", "paced");
    for (std::size_t i = 0; i < vf->stage_process_ns.size(); ++i) {
      const auto& [stage, ns] = vf->stage_process_ns[i];
      const bool has_paced = paced != nullptr && i < paced->stage_process_ns.size() &&
                             paced->stage_process_ns[i].first == stage;
      std::printf("  %-33s %8.0f %8.0f\n", stage.c_str(), ns,
                  has_paced ? paced->stage_process_ns[i].second : 0.0);
    }
  }
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) == 3) {
    std::printf("\nload average at the end: %.2f %.2f %.2f (2 cores, shared)\n", load[0], load[1],
                load[2]);
  }
  std::printf("(a run missing here was filtered out or failed)\n");
  return status;
}

void Register(const std::string& name, const std::string& variant, bool tbb, bool paced,
              Origin origin) {
  benchmark::RegisterBenchmark(name.c_str(), BM_Run, variant, tbb, paced, origin)
      ->Iterations(1)
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond);
}

void RegisterAll() {
  for (const auto& [group, origin] :
       {std::pair{"Paced/", Origin::kEmit}, std::pair{"PacedFromSlot/", Origin::kSlot}}) {
    for (const bool tbb : {false, true}) {
      const std::string name = std::string(group) + (tbb ? "tbb" : "vtpipe");
      Register(name, name, tbb, true, origin);
    }
  }
  // Alternating rounds, so that a change in the machine's load hits both variants.
  for (int round = 1; round <= g_options.free_rounds; ++round) {
    for (const bool tbb : {false, true}) {
      const std::string variant = std::string("FreeRunning/") + (tbb ? "tbb" : "vtpipe");
      Register(variant + "/round:" + std::to_string(round), variant, tbb, false, Origin::kVirtual);
    }
  }
  benchmark::RegisterBenchmark("Scaling/arrays_and_taxels",
                               [](benchmark::State& state) {
                                 for (auto _ : state) {
                                   if (RunScalingTable(g_options.scaling) != 0) {
                                     state.SkipWithError("a scaling run failed");
                                   }
                                 }
                               })
      ->Iterations(1)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("Direct/one_finger_one_thread", BM_Direct)
      ->Iterations(1)
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond);
}

/// "1,2,4,8" → {1, 2, 4, 8}; entries that are not positive numbers are left out.
std::vector<int> IntList(const char* text) {
  std::vector<int> values;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, ',')) {
    const int v = std::atoi(item.c_str());
    if (v > 0) values.push_back(v);
  }
  return values;
}

/// Reads and removes this bench's own flags.
void ParseOwnFlags(int& argc, char** argv) {
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg.starts_with("--paced_seconds=")) {
      g_options.paced_seconds = std::atof(argv[i] + 16);
    } else if (arg.starts_with("--free_frames=")) {
      g_options.free_frames = std::atoll(argv[i] + 14);
    } else if (arg.starts_with("--free_rounds=")) {
      g_options.free_rounds = std::atoi(argv[i] + 14);
    } else if (arg.starts_with("--fingers=")) {
      g_options.scaling.arrays = IntList(argv[i] + 10);
    } else if (arg.starts_with("--taxels=")) {
      g_options.scaling.taxels_per_side = IntList(argv[i] + 9);
    } else if (arg.starts_with("--scaling_frames=")) {
      g_options.scaling.frames = std::atoll(argv[i] + 17);
    } else if (arg == "--print_graph") {
      g_options.print_graph = true;
    } else {
      argv[out++] = argv[i];
    }
  }
  argc = out;
}

}  // namespace
}  // namespace vtp::bench

int main(int argc, char** argv) {
  using namespace vtp::bench;
  ParseOwnFlags(argc, argv);
  if (!(g_options.paced_seconds > 0) || g_options.free_frames < 100 || g_options.free_rounds < 1 ||
      g_options.scaling.frames < 1 || g_options.scaling.arrays.empty() ||
      g_options.scaling.taxels_per_side.empty()) {
    std::fprintf(stderr,
                 "pipeline_bench: need --paced_seconds > 0 (got %g), --free_frames >= 100 (got "
                 "%lld), --free_rounds >= 1 (got %d), --scaling_frames >= 1 and non-empty "
                 "--fingers=1,2,... and --taxels=8,16,...\n",
                 g_options.paced_seconds, static_cast<long long>(g_options.free_frames),
                 g_options.free_rounds);
    return 1;
  }
  g_dds_domain = static_cast<int>(::getpid() % 100) + 100;  // apart from other processes
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  Inputs inputs;
  try {
    inputs = RenderInputs();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pipeline_bench: %s\n", e.what());
    return 1;
  }
  SetSharedInputs(&inputs);
  const auto participant = BenchParticipant(g_dds_domain);  // made once, outside the runs
  RegisterAll();
  benchmark::RunSpecifiedBenchmarks();
  const int status = PrintSummary(inputs);
  benchmark::Shutdown();
  return status;
}
