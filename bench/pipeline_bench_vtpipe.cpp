#include "bench/pipeline_bench_vtpipe.h"

#include <chrono>
#include <exception>
#include <memory>
#include <sstream>
#include <thread>

#include "bench/pipeline_bench_stages.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "stages/dds/dds_publish.h"
#include "stages/fusion/twist_fusion_stage.h"

namespace vtp::bench {

namespace {

constexpr std::int64_t kRunTimeoutNs = 60'000'000'000;

// One thread per finger runs its whole chain, source to DDS write, so a frame never
// changes threads. Its replay of the camera's poses and its kinematics (30 Hz each) run
// on it too, listed before the tactile source: sources run in file order, so the first
// pose and sensor pose are there before the first frame (as the TBB variant puts them
// before it starts), which makes free-running runs deterministic. VisualServo is listed
// before TwistFusion: with ties in file order it runs first in each pass, so the fusion
// samples the visual twist of the same frame.
void AppendFinger(std::ostringstream& y, int f, const RunSpec& spec) {
  const std::string n = FingerName(f);
  y << "  " << n << "_camera:\n    kind: " << PoseReplay::kKind << "\n    group: " << n
    << "\n    params: {rate_hz: " << kCameraRateHz
    << ", hold_first: " << (spec.paced ? "false" : "true") << "}\n";
  y << "  " << n << "_kinematics:\n    kind: " << Kinematics::kKind << "\n    group: " << n
    << "\n    params: {finger: " << f << "}\n";
  y << "  " << n << "_array:\n    kind: " << TactileReplay::kKind << "\n    group: " << n
    << "\n    params: {finger: " << f << ", rate_hz: " << (spec.paced ? kTactileRateHz : 0)
    << ", frames: " << spec.frames_per_finger << ", origin: "
    << (spec.origin == Origin::kSlot      ? "slot"
        : spec.origin == Origin::kVirtual ? "virtual"
                                          : "emit")
    << "}\n";
  const std::pair<const char*, std::string> stages[] = {
      {"calib: {kind: TaxelCalibration", CalibrationParamsYaml()},
      {"features: {kind: ContactFeatures", FeatureParamsYaml()},
      {"tactile_servo: {kind: TactileServo", TactileServoParamsYaml(f)},
      {"visual_servo: {kind: VisualServo", VisualServoParamsYaml(f)},
      {"fusion: {kind: TwistFusion", FusionParamsYaml(f)},
  };
  for (const auto& [head, params] : stages) {
    y << "  " << n << "_" << head << ", group: " << n << ",\n    params: " << params << "}\n";
  }
}

void AppendConnections(std::ostringstream& y, int f) {
  const std::string n = FingerName(f);
  const std::pair<std::string, std::string> queue[] = {
      {"_array.frames", "_calib.raw"},
      {"_calib.frames", "_features.frames"},
      {"_features.contacts", "_tactile_servo.contacts"},
      {"_features.contacts", "_visual_servo.contacts"},
      {"_tactile_servo.twist", "_fusion.tactile"},
  };
  for (const auto& [from, to] : queue) {
    y << "  - {from: " << n << from << ", to: " << n << to << ", capacity: " << kCapacity
      << ", overflow: block}\n";
  }
  // Latest (sample-and-hold) inputs: drop_oldest, their default.
  y << "  - {from: " << n << "_visual_servo.twist, to: " << n << "_fusion.visual}\n";
  y << "  - {from: " << n << "_camera.poses, to: " << n << "_visual_servo.object}\n";
  y << "  - {from: " << n << "_kinematics.pose, to: " << n << "_visual_servo.sensor_pose}\n";
}

}  // namespace

std::string VtpipeGraphYaml(const RunSpec& spec) {
  std::ostringstream y;
  y << "name: pipeline_bench_" << (spec.paced ? "paced" : "free_running") << "\n";
  y << "clock: realtime\n";
  y << "groups:\n  left: {wait: spin_then_park}\n  right: {wait: spin_then_park}\n";
  y << "stages:\n";
  for (int f = 0; f < kFingers; ++f) AppendFinger(y, f, spec);
  y << "connections:\n";
  for (int f = 0; f < kFingers; ++f) AppendConnections(y, f);
  y << "publish:\n";
  for (int f = 0; f < kFingers; ++f) {
    y << "  - {from: " << FingerName(f) << "_fusion.twist, topic: " << TwistTopic(f)
      << ", qos: sensor, transport: shm, domain: " << spec.dds_domain
      << ", group: " << FingerName(f) << ", capacity: " << kCapacity << ", overflow: block}\n";
  }
  return y.str();
}

RunResult RunVtpipe(const RunSpec& spec) {
  RunResult r;
  try {
    std::unique_ptr<Graph> graph =
        Graph::FromText(VtpipeGraphYaml(spec), "pipeline_bench.yaml", BenchCatalog());
    const Stage* sources[kFingers];
    const io::DdsPublish* publishers[kFingers];
    for (int f = 0; f < kFingers; ++f) {
      sources[f] = graph->FindStage(std::string(FingerName(f)) + "_array");
      publishers[f] =
          static_cast<const io::DdsPublish*>(graph->FindStage("publish:" + TwistTopic(f)));
    }
    // Paced runs time every frame, for exact latency percentiles; free-running ones keep
    // the default sampling (every 16th Process call), whose cost is the framework's.
    RunOptions options;
    if (spec.paced) options.timing_every = 1;
    Executor executor(*graph, options);
    // Timed from the threads' start: Start() first runs every stage's Start (the DDS
    // writers are made there; the TBB variant makes them before its clock starts too).
    TactileSourcesFinished().Reset();
    executor.Start();
    const std::int64_t cpu0 = ProcessCpuNs();
    const std::int64_t t0 = SteadyNowNs();
    // The tactile sources finish by themselves (and say so); the pose sources then stop.
    while (!executor.finished() &&
           !TactileSourcesFinished().WaitFor(kFingers, std::chrono::milliseconds(20))) {
      if (SteadyNowNs() - t0 > kRunTimeoutNs) {
        r.error = "vtpipe run did not end within 60 s";
        break;
      }
    }
    executor.RequestStop();
    executor.Join();
    r.wall_ns = SteadyNowNs() - t0;
    r.cpu_ns = ProcessCpuNs() - cpu0;
    if (const auto failure = executor.failure()) {
      r.error = "stage " + failure->stage + ": " + failure->message;
    }
    for (int f = 0; f < kFingers; ++f) {
      const auto i = static_cast<std::size_t>(f);
      r.twists[i] = publishers[f]->published();
      const auto* fusion =
          static_cast<const TwistFusion*>(graph->FindStage(std::string(FingerName(f)) + "_fusion"));
      r.last_twist[i] = fusion->last_twist();
      r.late_frames += sources[f]->metrics().late_frames.Get();
      r.finger_latency[i] = publishers[f]->metrics().latency_ns.Summarize();
      if (publishers[f]->write_failures() != 0) r.error = "DDS write failures";
    }
    for (const Stage* stage : graph->stages()) {
      if (stage->name().starts_with("left_") || stage == publishers[0]) {
        r.stage_process_ns.emplace_back(stage->name(),
                                        stage->metrics().process_ns.Summarize().mean_ns);
      }
    }
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  return r;
}

}  // namespace vtp::bench
