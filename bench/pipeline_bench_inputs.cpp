// Pre-rendering of the bench's inputs: TactileSim frames for both fingers, and object
// poses from a simulated camera (CameraSim → MarkerPose, run as a `clock: simulated`
// vtpipe graph). Both are timed, so the output can say why they are replayed rather
// than rendered live.

#include <memory>
#include <stdexcept>
#include <string>

#include "bench/pipeline_bench_common.h"
#include "bench/pipeline_bench_stages.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "pipeline/params.h"
#include "stages/sim/tactile_sim_model.h"

namespace vtp::bench {

namespace {

/// Two seconds: one press_hold_release cycle on a circle of the same period, so the
/// loop closes without a jump in the contact (only noise and drift differ).
constexpr int kTactileFrames = 3800;
constexpr int kCameraFrames = 60;  // two seconds at 30 Hz: one period of the object's motion

TactileSimParams FingerSimParams(int finger) {
  TactileSimParams p;
  p.rows = 16;
  p.cols = 16;
  p.pitch_m = 0.005;
  p.rate_hz = kTactileRateHz;
  p.seed = 1 + finger;
  p.sensor_id = finger;
  p.indenter = "sphere";
  p.peak_force_n = 1.2;
  p.motion = "press_hold_release";
  p.press_period_s = 2.0;
  p.path_period_s = 2.0;
  p.path_radius_m = 0.01;
  ValidateParams(p);
  return p;
}

std::vector<TactileFrame> RenderTactile(int finger) {
  TactileSimModel model(FingerSimParams(finger));
  std::vector<TactileFrame> frames(kTactileFrames);
  ContactTruth truth;
  for (int k = 0; k < kTactileFrames; ++k) {
    model.Render(k / kTactileRateHz, frames[static_cast<std::size_t>(k)], truth);
  }
  return frames;
}

// graphs/marker_pose.yaml's scene, its motion period shortened to the two seconds
// rendered, with the camera at the world origin so that MarkerPose gives X_WO.
constexpr const char* kCameraGraph = R"(name: pipeline_bench_camera
clock: simulated
stages:
  camera:
    kind: CameraSim
    params: {rate_hz: 30, width_px: 640, height_px: 480, focal_length_px: 600,
             marker_dictionary: DICT_APRILTAG_36h11, marker_id: 3, marker_size_m: 0.04,
             object_z_m: 0.5, object_roll_rad: 0.35, object_motion: sinusoidal,
             object_amplitude_x_m: 0.05, object_amplitude_pitch_rad: 0.2, object_period_s: 2,
             noise_sigma: 2, patch_1_name: ""}
  marker:
    kind: MarkerPose
    params: {detector: aruco, dictionary: DICT_APRILTAG_36h11, marker_size_m: 0.04,
             marker_ids: "3", object: object, X_WC: "0,0,0,0,0,0", tracking: true}
  sink:
    kind: BenchPoseCollector
connections:
  - {from: camera.frames, to: marker.frames, capacity: 8, overflow: block}
  - {from: marker.poses, to: sink.poses, capacity: 64, overflow: block}
)";

std::vector<MarkerPose> RenderPoses() {
  std::unique_ptr<Graph> graph = Graph::FromText(kCameraGraph, "camera.yaml", BenchCatalog());
  Executor executor(*graph, RunOptions{.max_frames = kCameraFrames});
  executor.Start();
  executor.Join();
  if (const auto failure = executor.failure()) {
    throw std::runtime_error("camera render: " + failure->stage + ": " + failure->message);
  }
  const auto& sink = static_cast<const PoseCollector&>(*graph->FindStage("sink"));
  std::vector<MarkerPose> poses = sink.poses();
  if (poses.size() != static_cast<std::size_t>(kCameraFrames)) {
    throw std::runtime_error("camera render: " + std::to_string(poses.size()) + " poses of " +
                             std::to_string(kCameraFrames));
  }
  for (std::size_t k = 0; k < poses.size(); ++k) {
    if (!poses[k].valid || !poses[k].has_world) {
      throw std::runtime_error("camera render: no world pose in frame " + std::to_string(k));
    }
  }
  return poses;
}

}  // namespace

Inputs RenderInputs() {
  Inputs in;
  std::int64_t t0 = SteadyNowNs();
  for (int f = 0; f < kFingers; ++f) in.frames[static_cast<std::size_t>(f)] = RenderTactile(f);
  in.tactile_render_ns = static_cast<double>(SteadyNowNs() - t0) / (kFingers * kTactileFrames);
  t0 = SteadyNowNs();
  in.poses = RenderPoses();
  in.camera_render_ns = static_cast<double>(SteadyNowNs() - t0) / kCameraFrames;
  return in;
}

}  // namespace vtp::bench
