#include "bench/pipeline_bench_scaling.h"

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>

#include "bench/pipeline_bench_common.h"
#include "bench/pipeline_bench_stages.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "stages/sim/tactile_sim_model.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp::bench {

namespace {

constexpr int kRenderedFrames = 3800;  // two seconds: one press-hold-release cycle
constexpr std::int64_t kRunTimeoutNs = 120'000'000'000;

/// Frames of one array size, rendered once and replayed by every array of that size.
std::map<int, std::vector<TactileFrame>>& Rendered() {
  static std::map<int, std::vector<TactileFrame>> rendered;
  return rendered;
}

const std::vector<TactileFrame>& FramesOfSide(int side) {
  std::vector<TactileFrame>& frames = Rendered()[side];
  if (!frames.empty()) return frames;
  TactileSimParams p;
  p.rows = side;
  p.cols = side;
  p.pitch_m = 0.005;
  p.rate_hz = kTactileRateHz;
  p.seed = 7;
  p.indenter = "sphere";
  p.peak_force_n = 1.2;
  p.motion = "press_hold_release";
  p.press_period_s = 2.0;
  p.path_period_s = 2.0;
  p.path_radius_m = 0.25 * side * p.pitch_m;
  ValidateParams(p);
  TactileSimModel model(p);
  frames.resize(kRenderedFrames);
  ContactTruth truth;
  for (int k = 0; k < kRenderedFrames; ++k) {
    model.Render(k / kTactileRateHz, frames[static_cast<std::size_t>(k)], truth);
  }
  return frames;
}

/// The chain of one array: replay → TaxelCalibration → ContactFeatures → TactileServo.
/// Arrays share the cores' threads: array a runs in group a mod (cores).
std::string ScalingGraphYaml(int arrays, int side, std::int64_t frames_per_array, int groups) {
  std::ostringstream y;
  y << "name: pipeline_bench_scaling\nclock: realtime\ngroups:\n";
  for (int g = 0; g < groups; ++g) y << "  g" << g << ": {wait: spin_then_park}\n";
  y << "stages:\n";
  for (int a = 0; a < arrays; ++a) {
    const std::string n = "a" + std::to_string(a);
    const std::string group = "g" + std::to_string(a % groups);
    y << "  " << n << "_array: {kind: " << ArrayReplay::kKind << ", group: " << group
      << ", params: {side: " << side << ", frames: " << frames_per_array << "}}\n";
    y << "  " << n << "_calib: {kind: TaxelCalibration, group: " << group
      << ", params: " << CalibrationParamsYaml() << "}\n";
    y << "  " << n << "_features: {kind: ContactFeatures, group: " << group
      << ", params: " << FeatureParamsYaml() << "}\n";
    y << "  " << n << "_servo: {kind: TactileServo, group: " << group
      << ", params: " << TactileServoParamsYaml(a % kFingers) << "}\n";
  }
  y << "connections:\n";
  for (int a = 0; a < arrays; ++a) {
    const std::string n = "a" + std::to_string(a);
    for (const auto& [from, to] :
         {std::pair{"_array.frames", "_calib.raw"}, std::pair{"_calib.frames", "_features.frames"},
          std::pair{"_features.contacts", "_servo.contacts"}}) {
      y << "  - {from: " << n << from << ", to: " << n << to << ", capacity: " << kCapacity
        << ", overflow: block}\n";
    }
  }
  return y.str();
}

struct ScalingResult {
  std::string error;
  std::uint64_t frames = 0;
  std::int64_t wall_ns = 0;
  std::int64_t cpu_ns = 0;
  double cores() const { return wall_ns > 0 ? static_cast<double>(cpu_ns) / wall_ns : 0.0; }
  double frames_per_s() const { return wall_ns > 0 ? frames * 1e9 / wall_ns : 0.0; }
  double cpu_ns_per_frame() const { return frames > 0 ? static_cast<double>(cpu_ns) / frames : 0; }
};

ScalingResult RunOne(int arrays, int side, std::int64_t frames) {
  ScalingResult r;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int groups = std::min(arrays, cores);
  const std::int64_t per_array = std::max<std::int64_t>(frames / arrays, 1);
  try {
    FramesOfSide(side);  // rendered before the clock starts
    std::unique_ptr<Graph> graph = Graph::FromText(
        ScalingGraphYaml(arrays, side, per_array, groups), "scaling.yaml", BenchCatalog());
    Executor executor(*graph, RunOptions{});
    executor.Start();
    const std::int64_t cpu0 = ProcessCpuNs();
    const std::int64_t t0 = SteadyNowNs();
    while (!executor.WaitFor(200'000'000)) {
      if (SteadyNowNs() - t0 > kRunTimeoutNs) {
        r.error = "did not end within 120 s";
        executor.RequestStop();
        break;
      }
    }
    executor.Join();
    r.wall_ns = SteadyNowNs() - t0;
    r.cpu_ns = ProcessCpuNs() - cpu0;
    if (const auto failure = executor.failure()) {
      r.error = "stage " + failure->stage + ": " + failure->message;
    }
    // Every frame the calibration emitted (all but its taring frames) reached a servo.
    std::uint64_t calibrated = 0;
    for (int a = 0; a < arrays; ++a) {
      const std::string n = "a" + std::to_string(a);
      r.frames += graph->FindStage(n + "_servo")->metrics().processed.Get();
      calibrated += graph->FindStage(n + "_calib")
                        ->outputs()
                        .front()
                        ->edges()
                        .front()
                        ->metrics()
                        .pushed.Get();
    }
    if (r.error.empty() && (r.frames != calibrated || calibrated == 0)) {
      r.error = "the servos saw " + std::to_string(r.frames) + " frames of the " +
                std::to_string(calibrated) + " calibrated";
    }
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  return r;
}

}  // namespace

ArrayReplay::ArrayReplay(const Params& p) : p_(p) {}

void ArrayReplay::Start() { rendered_ = &FramesOfSide(p_.side); }

void ArrayReplay::Process() {
  const std::vector<TactileFrame>& rendered = *rendered_;
  frames.Emit(rendered[static_cast<std::size_t>(next_) % rendered.size()],
              (next_ + 1) * kTactilePeriodNs);
  if (++next_ >= p_.frames) Finish();
}

int RunScalingTable(const ScalingOptions& options) {
  int status = 0;
  std::printf(
      "\nScaling: the tactile chain (replay -> TaxelCalibration -> ContactFeatures -> "
      "TactileServo) of N arrays, free-running, %lld frames per run shared among the arrays, "
      "array a in group a mod %u (one thread per core)\n",
      static_cast<long long>(options.frames), std::max(1u, std::thread::hardware_concurrency()));
  std::printf("%7s %8s %12s %7s %15s %14s %12s %10s\n", "arrays", "taxels", "frames/s", "cores",
              "frames/s/core", "CPU ns/frame", "ns/taxel", "vs 1 array");
  std::map<int, double> one_array_cpu;
  std::map<int, double> most_arrays_cpu;
  int most_arrays = 0;
  for (const int side : options.taxels_per_side) {
    if (side * side > kMaxTaxels) {
      std::printf(
          "%7s %5dx%-2d  not run: a TactileFrame holds at most %d taxels (kMaxTaxels, "
          "32x32)\n",
          "-", side, side, kMaxTaxels);
      continue;
    }
    for (const int arrays : options.arrays) {
      const ScalingResult r = RunOne(arrays, side, options.frames);
      if (!r.error.empty()) {
        std::printf("%7d %5dx%-2d  FAILED: %s\n", arrays, side, side, r.error.c_str());
        status = 1;
        continue;
      }
      const double cpu = r.cpu_ns_per_frame();
      if (!one_array_cpu.contains(side)) one_array_cpu[side] = cpu;
      most_arrays_cpu[side] = cpu;
      most_arrays = std::max(most_arrays, arrays);
      std::printf("%7d %5dx%-2d %12.0f %7.2f %15.0f %14.0f %12.2f %10.2f\n", arrays, side, side,
                  r.frames_per_s(), r.cores(), r.frames_per_s() / std::max(r.cores(), 1e-9), cpu,
                  cpu / (side * side), cpu / one_array_cpu[side]);
    }
  }
  if (one_array_cpu.contains(16) && most_arrays_cpu.contains(16)) {
    const double growth = most_arrays_cpu[16] / one_array_cpu[16] - 1;
    std::printf(
        "goal CPU per frame of %d arrays within 15 %% of one array's (16x16): %+.1f %% -> %s\n",
        most_arrays, growth * 100, growth <= 0.15 ? "met" : "NOT met");
  }
  return status;
}

}  // namespace vtp::bench
