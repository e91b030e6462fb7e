/// @file
/// vision_bench (marker part): detection + pose, ms per frame, on the same CameraSim
/// frames at 640x480 (f = 600 px) and 1280x720 (f = 900 px): a 40 mm DICT_APRILTAG_36h11
/// tag at 0.5 m moving (sinusoidal translation and tilt), noise sigma 2.
///   OpenCV     cv::aruco::detectMarkers (default parameters) + estimatePoseSingleMarkers
///   AprilTag/d libapriltag tag36h11, quad_decimate d (1, 2), refine_edges, + its own
///              estimate_tag_pose (orthogonal iteration)
///   vtp        the MarkerPose stage through the stage harness: its default path
///              (libapriltag acquisition, tracking in the regions of known tags) with
///              tracking off (every frame acquired) and on; and the former default
///              (detector aruco) tracked
/// Each run also reports the median translation and rotation error against the truth.
/// After the runs, a table with the speed ratio against libapriltag at decimate 2 and the
/// goals met / not met, then the recall tables of vision_bench_recall.h (every condition
/// of the realistic test set, both sizes, the tutorial photos, 1000 clutter frames).
/// --recall_frames=N sets the frames per condition (default 30; 0 skips the tables).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <apriltag/apriltag.h>
#include <apriltag/apriltag_pose.h>
#include <apriltag/tag36h11.h>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/aruco.hpp>
#include <opencv2/core/eigen.hpp>

#include "bench/vision_bench_recall.h"
#include "pipeline/params.h"
#include "stages/camera_sim/camera_sim_model.h"
#include "stages/marker/marker_pose.h"
#include "stages/vision/image_pool.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

constexpr int kFrames = 60;  // each run: exactly 2 passes, errors over all of the first

struct Sequence {
  CameraModel camera;
  std::vector<cv::Mat> images;
  std::vector<Eigen::Isometry3d> X_CM;  // truth
};

CameraSimParams SimParams(int width, int height, double f) {
  CameraSimParams p;
  p.width_px = width;
  p.height_px = height;
  p.focal_length_px = f;
  p.noise_sigma = 2;
  p.marker_dictionary = "DICT_APRILTAG_36h11";
  p.marker_id = 0;
  p.marker_size_m = 0.04;
  p.object.motion = "sinusoidal";
  p.object.z_m = 0.5;
  p.object.roll_rad = 0.35;
  p.object.pitch_rad = -0.25;
  p.object.amplitude_x_m = 0.05;
  p.object.amplitude_y_m = 0.03;
  p.object.amplitude_roll_rad = 0.2;
  p.object.amplitude_pitch_rad = 0.2;
  p.object.period_s = 4;
  for (PatchParams& patch : p.patches) patch.name.clear();
  return p;
}

const Sequence& Frames(int width) {
  static std::map<int, Sequence> cache;
  auto it = cache.find(width);
  if (it != cache.end()) return it->second;
  const int height = width == 640 ? 480 : 720;
  const double f = width == 640 ? 600 : 900;
  CameraSimParams params = SimParams(width, height, f);
  ValidateParams(params);
  CameraSimModel model(params);
  Sequence s;
  s.camera = model.camera(0);
  for (int i = 0; i < kFrames; ++i) {
    const double t = i / params.rate_hz;
    cv::Mat image;
    CameraTruth truth;
    model.Render(0, model.PosesAt(t), t, i, image, truth);
    s.images.push_back(image);
    s.X_CM.push_back(truth.markers[0].X_CM.ToIsometry());
  }
  return cache.emplace(width, std::move(s)).first->second;
}

/// Median translation (m) and rotation (rad) errors; a missed frame counts as 1 m / pi.
struct Errors {
  std::vector<double> t, r;
  void Add(const Eigen::Isometry3d* estimate, const Eigen::Isometry3d& truth) {
    if (estimate == nullptr) {
      t.push_back(1);
      r.push_back(M_PI);
      return;
    }
    t.push_back((estimate->translation() - truth.translation()).norm());
    r.push_back(Eigen::AngleAxisd(estimate->linear().transpose() * truth.linear()).angle());
  }
  static double Median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  }
  void Report(benchmark::State& state) {
    state.counters["t_err_mm"] = Median(t) * 1e3;
    state.counters["r_err_deg"] = Median(r) * 180 / M_PI;
  }
};

Eigen::Isometry3d FromRvecTvec(const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  cv::Matx33d R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d r;
  cv::cv2eigen(cv::Mat(R), r);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = r;
  X.translation() = Eigen::Vector3d(tvec[0], tvec[1], tvec[2]);
  return X;
}

void SetFrameCounters(benchmark::State& state) { state.SetItemsProcessed(state.iterations()); }

void BM_OpenCv(benchmark::State& state) {
  const Sequence& s = Frames(static_cast<int>(state.range(0)));
  const auto dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  const auto parameters = cv::aruco::DetectorParameters::create();
  const cv::Mat K = s.camera.CameraMatrix(), dist = s.camera.DistortionCoefficients();
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<cv::Vec3d> rvecs, tvecs;
  Errors errors;
  std::size_t k = 0;
  for (auto _ : state) {
    cv::aruco::detectMarkers(s.images[k], dictionary, corners, ids, parameters);
    cv::aruco::estimatePoseSingleMarkers(corners, 0.04, K, dist, rvecs, tvecs);
    if (errors.t.size() < kFrames) {
      if (ids.size() == 1) {
        const Eigen::Isometry3d X = FromRvecTvec(rvecs[0], tvecs[0]);
        errors.Add(&X, s.X_CM[k]);
      } else {
        errors.Add(nullptr, s.X_CM[k]);
      }
    }
    k = k + 1 == s.images.size() ? 0 : k + 1;
  }
  errors.Report(state);
  SetFrameCounters(state);
}

void BM_AprilTag(benchmark::State& state) {
  const Sequence& s = Frames(static_cast<int>(state.range(0)));
  apriltag_family_t* family = tag36h11_create();
  apriltag_detector_t* detector = apriltag_detector_create();
  apriltag_detector_add_family_bits(detector, family, 2);
  detector->quad_decimate = static_cast<float>(state.range(1));
  detector->nthreads = 1;
  Errors errors;
  std::size_t k = 0;
  // libapriltag 3.3's estimate_tag_pose frame is OpenCV's marker frame turned by pi
  // about y (measured against the truth). Its pixel centres are at +0.5.
  Eigen::Isometry3d flip = Eigen::Isometry3d::Identity();
  flip.linear() = Eigen::Vector3d(-1, 1, -1).asDiagonal();
  for (auto _ : state) {
    cv::Mat image = s.images[k];
    image_u8_t im{image.cols, image.rows, static_cast<std::int32_t>(image.step[0]), image.data};
    zarray_t* detections = apriltag_detector_detect(detector, &im);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    bool found = false;
    if (zarray_size(detections) == 1) {
      apriltag_detection_t* det = nullptr;
      zarray_get(detections, 0, &det);
      apriltag_detection_info_t info{
          det, 0.04, s.camera.fx, s.camera.fy, s.camera.cx + 0.5, s.camera.cy + 0.5};
      apriltag_pose_t pose;
      estimate_tag_pose(&info, &pose);
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) X.linear()(r, c) = MATD_EL(pose.R, r, c);
        X.translation()(r) = MATD_EL(pose.t, r, 0);
      }
      X = X * flip;
      // Debian's libapriltag does not export matd_destroy; a matd_t is one malloc.
      std::free(pose.R);
      std::free(pose.t);
      found = true;
    }
    apriltag_detections_destroy(detections);
    if (errors.t.size() < kFrames) errors.Add(found ? &X : nullptr, s.X_CM[k]);
    k = k + 1 == s.images.size() ? 0 : k + 1;
  }
  apriltag_detector_destroy(detector);
  tag36h11_destroy(family);
  errors.Report(state);
  SetFrameCounters(state);
}

void BM_Vtp(benchmark::State& state) {
  const Sequence& s = Frames(static_cast<int>(state.range(0)));
  MarkerPoseParams params;
  params.marker_ids = "0";
  params.tracking = state.range(1) != 0;
  if (state.range(2) != 0) params.detector = "aruco";
  MarkerPoseStage stage(params);
  testing::StageHarness harness(stage, 4);
  harness.Watch<MarkerPose>("poses");
  const ImageFormat format{s.images[0].cols, s.images[0].rows, 1};
  auto pool = ImagePool::Create(format, 4);
  std::vector<CameraFrame> frames(s.images.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    frames[i].index = static_cast<std::int64_t>(i);
    frames[i].intrinsics = s.camera;
    frames[i].image = pool->Acquire();
    s.images[i].copyTo(frames[i].image.MutableView());
    if (i + 1 == 4) break;  // the pool holds 4; frames reuse them below
  }
  Errors errors;
  std::size_t k = 0;
  std::vector<Message<MarkerPose>> out;
  for (auto _ : state) {
    state.PauseTiming();
    CameraFrame& frame = frames[k % 4];
    s.images[k].copyTo(frame.image.MutableView());
    state.ResumeTiming();
    harness.Feed("frames", frame);
    harness.Process();
    out = harness.Drain<MarkerPose>("poses");
    if (errors.t.size() < kFrames) {
      if (!out.empty() && out[0].payload.valid) {
        const Eigen::Isometry3d X = out[0].payload.markers[0].X_CM.ToIsometry();
        errors.Add(&X, s.X_CM[k]);
      } else {
        errors.Add(nullptr, s.X_CM[k]);
      }
    }
    k = k + 1 == s.images.size() ? 0 : k + 1;
  }
  errors.Report(state);
  state.counters["tracked"] = static_cast<double>(stage.tracked_frames()) /
                              static_cast<double>(std::max<std::uint64_t>(1, stage.valid_poses()));
  SetFrameCounters(state);
}

class CapturingReporter : public benchmark::ConsoleReporter {
 public:
  explicit CapturingReporter(OutputOptions options) : ConsoleReporter(options) {}
  void ReportRuns(const std::vector<Run>& reports) override {
    for (const Run& run : reports) {
      if (run.error_occurred || run.run_type != Run::RT_Iteration) continue;
      Result& r = results_[run.run_name.function_name + "/" + run.run_name.args];
      r.ms = run.GetAdjustedCPUTime();  // the runs' unit is ms
      const auto t = run.counters.find("t_err_mm");
      const auto a = run.counters.find("r_err_deg");
      if (t != run.counters.end()) r.t_err_mm = t->second.value;
      if (a != run.counters.end()) r.r_err_deg = a->second.value;
    }
    ConsoleReporter::ReportRuns(reports);
  }
  struct Result {
    double ms = 0, t_err_mm = 0, r_err_deg = 0;
  };
  Result Get(const std::string& name) const {
    const auto it = results_.find(name);
    return it == results_.end() ? Result{} : it->second;
  }

 private:
  std::map<std::string, Result> results_;
};

const char* Verdict(bool met) { return met ? "met" : "NOT MET"; }

bool PrintTable(const CapturingReporter& reporter) {
  std::printf(
      "\nMarker detection + pose (CPU ms/frame; speed-up = libapriltag d2 time / time; "
      "error ratio = t_err / the better libapriltag t_err, d1 or d2)\n");
  std::printf("%-10s %-26s %10s %10s %10s %9s %9s\n", "size", "method", "ms/frame", "t_err_mm",
              "r_err_deg", "speed-up", "err ratio");
  bool all = true;
  std::string verdicts;
  for (const int w : {640, 1280}) {
    const std::string size = w == 640 ? "640x480" : "1280x720";
    const std::string arg = "/" + std::to_string(w);
    const auto base = reporter.Get("AprilTag" + arg + "/2");
    const double best_t_err_mm =
        std::min(reporter.Get("AprilTag" + arg + "/1").t_err_mm, base.t_err_mm);
    const std::pair<std::string, std::string> rows[] = {
        {"OpenCV aruco", "OpenCV" + arg},
        {"libapriltag d1", "AprilTag" + arg + "/1"},
        {"libapriltag d2", "AprilTag" + arg + "/2"},
        {"vtp default acquire", "vtp" + arg + "/0/0"},
        {"vtp default track", "vtp" + arg + "/1/0"},
        {"vtp aruco track (old)", "vtp" + arg + "/1/1"},
    };
    for (const auto& [label, name] : rows) {
      const auto r = reporter.Get(name);
      std::printf("%-10s %-26s %10.3f %10.3f %10.3f %9.2f %9.2f\n", size.c_str(), label.c_str(),
                  r.ms, r.t_err_mm, r.r_err_deg, r.ms > 0 ? base.ms / r.ms : 0,
                  best_t_err_mm > 0 ? r.t_err_mm / best_t_err_mm : 0);
    }
    const auto acquire = reporter.Get("vtp" + arg + "/0/0");
    const auto track = reporter.Get("vtp" + arg + "/1/0");
    const bool tracked_fast = track.ms > 0 && base.ms / track.ms >= 2;
    const bool acquire_fast = acquire.ms > 0 && acquire.ms <= base.ms;
    const bool accurate = best_t_err_mm > 0 && track.t_err_mm <= 1.2 * best_t_err_mm &&
                          acquire.t_err_mm <= 1.2 * best_t_err_mm;
    char line[600];
    std::snprintf(line, sizeof line,
                  "%-10s tracked >= 2x libapriltag d2: %.2fx %s; acquisition no slower than d2: "
                  "%.2fx %s; t_err <= 1.2x libapriltag: %.2fx (track), %.2fx (acquire) %s\n",
                  size.c_str(), track.ms > 0 ? base.ms / track.ms : 0, Verdict(tracked_fast),
                  acquire.ms > 0 ? base.ms / acquire.ms : 0, Verdict(acquire_fast),
                  best_t_err_mm > 0 ? track.t_err_mm / best_t_err_mm : 0,
                  best_t_err_mm > 0 ? acquire.t_err_mm / best_t_err_mm : 0, Verdict(accurate));
    verdicts += line;
    all = all && tracked_fast && acquire_fast && accurate;
  }
  std::printf("\nGoals (speed ratios from this run, side by side):\n%s", verdicts.c_str());
  return all;
}

/// --recall_frames=N, removed from argv; 30 without it.
int TakeRecallFrames(int& argc, char** argv) {
  int frames = 30;
  int out = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg.starts_with("--recall_frames=")) {
      frames = std::stoi(arg.substr(16));
    } else {
      argv[out++] = argv[i];
    }
  }
  argc = out;
  return frames;
}

}  // namespace
}  // namespace vtp

int main(int argc, char** argv) {
  const int recall_frames = vtp::TakeRecallFrames(argc, argv);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  for (const int w : {640, 1280}) {
    benchmark::RegisterBenchmark("OpenCV", &vtp::BM_OpenCv)
        ->Arg(w)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(2 * vtp::kFrames);
    for (const int d : {1, 2}) {
      benchmark::RegisterBenchmark("AprilTag", &vtp::BM_AprilTag)
          ->Args({w, d})
          ->Unit(benchmark::kMillisecond)
          ->Iterations(2 * vtp::kFrames);
    }
    for (const auto& [tracking, aruco] : {std::pair{0, 0}, {1, 0}, {1, 1}}) {
      benchmark::RegisterBenchmark("vtp", &vtp::BM_Vtp)
          ->Args({w, tracking, aruco})
          ->Unit(benchmark::kMillisecond)
          ->Iterations(2 * vtp::kFrames);
    }
  }
  vtp::CapturingReporter reporter(benchmark::ConsoleReporter::OO_Tabular);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  bool met = vtp::PrintTable(reporter);
  if (recall_frames > 0) {
    met = vtp::PrintRecallTable(640, 480, 600, recall_frames) && met;
    met = vtp::PrintRecallTable(1280, 720, 900, recall_frames) && met;
    met = vtp::PrintPhotoRecall("../shared/data/aruco-tutorial") && met;
    met = vtp::PrintClutterFalseDetections(640, 480, 1000) && met;
  }
  std::printf("\nAll goals: %s\n", vtp::Verdict(met));
  benchmark::Shutdown();
  return 0;
}
