// `vtpipe markers`: marker detection and pose on image files (markers_command.h).
#include "apps/vtpipe/markers_command.h"

#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "apps/vtpipe/commands.h"
#include "apps/vtpipe/json_output.h"
#include "pipeline/config_error.h"
#include "stages/marker/marker_detector.h"
#include "stages/marker/marker_pose.h"
#include "stages/marker/marker_pose_estimator.h"
#include "stages/vision/camera_model.h"

namespace vtp::cli {

namespace {

struct MarkersArgs {
  std::vector<std::string> images;
  std::string camera;
  std::string dictionary = "DICT_APRILTAG_36h11";
  double size_m = 0;
  std::string detector = "default";
  int expected_markers = 0;  ///< default path: 0 = unknown, search until nothing more is found
  std::string refinement = "edges";
  bool json = false;
};

double Num(double v) { return Rounded(v, "%.6g"); }

/// `default`: the MarkerPose stage's full-frame acquisition (aruco first, libapriltag at
/// decimate 2, then 1, while a marker may have been missed). With no --expect the number
/// of markers is unknown, so every step runs: nothing aruco or decimate 2 would miss is
/// lost. `aruco`: OpenCV aruco; `apriltag`: libapriltag at decimate 1; both edge-refined
/// like the default unless --refine says otherwise.
MarkerDetectorOptions DetectorOptionsForCli(const MarkersArgs& args) {
  MarkerDetectorOptions options;
  if (args.detector == "default") {
    MarkerPoseParams params;
    params.dictionary = args.dictionary;
    options = DetectorOptionsFor(params);
    options.expected_markers =
        args.expected_markers > 0 ? args.expected_markers : std::numeric_limits<int>::max();
    options.apriltag_backoff_searches = 1;  // images are independent: no back-off
  } else {
    options.backend =
        args.detector == "apriltag" ? MarkerBackend::kAprilTag : MarkerBackend::kAruco;
    options.dictionary = args.dictionary;
    options.apriltag_quad_decimate = 1;
  }
  options.refinement.method = args.refinement == "none"     ? CornerRefinement::kNone
                              : args.refinement == "subpix" ? CornerRefinement::kSubpix
                                                            : CornerRefinement::kEdges;
  return options;
}

int Markers(const MarkersArgs& args) {
  CameraModel camera;
  std::unique_ptr<MarkerDetector> detector;
  try {
    camera = LoadCameraModel(args.camera);
    detector = std::make_unique<MarkerDetector>(DetectorOptionsForCli(args));
    RefinerCamera refiner;
    refiner.camera_matrix = cv::Matx33d(camera.CameraMatrix());
    if (camera.has_distortion()) refiner.distortion = camera.DistortionCoefficients();
    detector->SetCamera(refiner);
  } catch (const ConfigError& e) {
    std::cerr << "vtpipe markers: " << (e.field().empty() ? args.camera + ": " : "") << e.what()
              << "\n";
    return kExitBadConfig;
  }
  if (!camera.valid()) {
    std::cerr << "vtpipe markers: " << args.camera
              << ": camera_matrix has no positive focal length\n";
    return kExitBadConfig;
  }
  int status = kExitOk;
  std::vector<DetectedMarker> found;
  for (const std::string& path : args.images) {
    const cv::Mat gray = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (gray.empty()) {
      std::cerr << "vtpipe markers: " << path << ": not a readable image\n";
      status = kExitBadConfig;
      continue;
    }
    found.clear();
    detector->Detect(gray, cv::Rect(), found);
    if (!args.json)
      std::printf("%s: %zu marker%s\n", path.c_str(), found.size(), found.size() == 1 ? "" : "s");
    for (const DetectedMarker& m : found) {
      MarkerPoseEstimatorOptions options;
      options.max_reprojection_error_px = 1e9;  // report the error, reject nothing
      MarkerPoseEstimator estimator(
          camera.CameraMatrix(), camera.DistortionCoefficients(),
          {ObjectMarker{m.id, args.size_m, Eigen::Isometry3d::Identity()}}, args.size_m, options);
      MarkerPose pose;
      const bool ok = estimator.Estimate({m}, pose);
      const Eigen::Quaterniond& q = pose.X_CO.rotation;
      const Eigen::Vector3d& t = pose.X_CO.translation_m;
      if (args.json) {
        Json corners = Json::array();
        for (const cv::Point2f& c : m.corners) corners.push_back({Num(c.x), Num(c.y)});
        Json line = {
            {"image", path}, {"id", m.id}, {"corners_px", std::move(corners)}, {"pose_valid", ok}};
        if (ok) {
          line["quaternion_wxyz"] = {Num(q.w()), Num(q.x()), Num(q.y()), Num(q.z())};
          line["translation_m"] = {Num(t.x()), Num(t.y()), Num(t.z())};
          line["reprojection_error_px"] = Num(pose.reprojection_error_px);
        }
        PrintJsonLine(std::cout, line);
      } else {
        std::printf("  id %d  corners", m.id);
        for (const cv::Point2f& c : m.corners) std::printf(" (%.2f, %.2f)", c.x, c.y);
        if (ok) {
          std::printf(
              "\n    q (w %.5f, x %.5f, y %.5f, z %.5f)  t (%.4f, %.4f, %.4f) m  reproj %.3f px\n",
              q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z(), pose.reprojection_error_px);
        } else {
          std::printf("\n    no pose (degenerate corners)\n");
        }
      }
    }
  }
  std::cout.flush();
  return status;
}

}  // namespace

void RegisterMarkersCommand(CLI::App& app, CommandList& commands) {
  auto args = std::make_shared<MarkersArgs>();
  CLI::App* cmd = app.add_subcommand(
      "markers",
      "detect fiducial markers in images; print id, corners, pose (X_CM: quaternion w,x,y,z\n"
      "and translation, m) and RMS reprojection error per marker. Exit 2 on a bad image or\n"
      "camera file (the other images are still processed).");
  cmd->add_option("images", args->images, "image files")->required();
  cmd->add_option("--camera", args->camera, "OpenCV calibration YAML")->required();
  cmd->add_option("--dict", args->dictionary, "DICT_* name or dictionary YAML file");
  cmd->add_option("--size-m", args->size_m, "marker side (black square), metres")
      ->required()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--detector", args->detector,
                  "default (the MarkerPose stage's acquisition: aruco, then libapriltag) |\n"
                  "aruco | apriltag (libapriltag at decimate 1)")
      ->check(CLI::IsMember({"default", "aruco", "apriltag"}));
  cmd->add_option("--expect", args->expected_markers,
                  "default detector: markers the image holds; once aruco or libapriltag at\n"
                  "decimate 2 finds that many (none small), the slower steps are skipped")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--refine", args->refinement, "corner refinement: edges | subpix | none")
      ->check(CLI::IsMember({"edges", "subpix", "none"}));
  cmd->add_flag("--json", args->json, "one JSON object per marker and line");
  commands.emplace_back(cmd, [args] { return Markers(*args); });
}

}  // namespace vtp::cli
