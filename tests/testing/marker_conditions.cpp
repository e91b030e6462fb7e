#include "tests/testing/marker_conditions.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <time.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "stages/camera_sim/camera_sim_model.h"
#include "stages/marker/marker_pose.h"

namespace vtp::testing {

namespace {

constexpr double kTagSizeM = 0.04;

CameraSimParams BaseParams(int width, int height, double f_px) {
  CameraSimParams p;
  p.width_px = width;
  p.height_px = height;
  p.focal_length_px = f_px;
  p.supersample = 3;
  p.noise_sigma = 2;
  p.marker_dictionary = "DICT_APRILTAG_36h11";
  p.marker_id = 7;
  p.marker_size_m = kTagSizeM;
  p.object.motion = "sinusoidal";
  // 0.5 m at f = 600 px: a 48 px tag; the distance scales with f so sizes stay in pixels.
  p.object.z_m = 0.5 * f_px / 600;
  p.object.roll_rad = 0.3;
  p.object.pitch_rad = -0.25;
  p.object.amplitude_x_m = 0.2 * p.object.z_m;
  p.object.amplitude_y_m = 0.12 * p.object.z_m;
  p.object.amplitude_roll_rad = 0.2;
  p.object.amplitude_pitch_rad = 0.2;
  p.object.amplitude_yaw_rad = 0.4;
  p.object.period_s = 3;
  for (PatchParams& patch : p.patches) patch.name.clear();
  return p;
}

}  // namespace

std::vector<std::string> RenderedConditionNames() {
  return {"clean",    "optical_blur", "motion_blur", "sensor_noise",  "jpeg_60",     "jpeg_90",
          "lighting", "small_tags",   "perspective", "finger_beside", "finger_over", "real_camera"};
}

MarkerTestSet RenderCondition(const std::string& name, int width, int height, double f_px,
                              int frames) {
  CameraSimParams p = BaseParams(width, height, f_px);
  const double scale = f_px / 600;  // distances that keep pixel sizes across resolutions
  if (name == "clean") {
  } else if (name == "optical_blur") {
    p.blur_sigma_px = 1.5;
  } else if (name == "motion_blur") {
    p.effects.motion_blur_px = 7;
    p.effects.motion_blur_angle_rad = 0.6;
  } else if (name == "sensor_noise") {
    p.noise_sigma = 10;
  } else if (name == "jpeg_60") {
    p.noise_sigma = 3;
    p.effects.jpeg_quality = 60;
  } else if (name == "jpeg_90") {
    p.noise_sigma = 3;
    p.effects.jpeg_quality = 90;
  } else if (name == "lighting") {
    p.effects.vignetting = 0.5;
    p.effects.light_gradient = 0.5;
    p.gain = 0.7;
  } else if (name == "small_tags") {  // 12–30 px across: z from 0.8 to 2.0 m at f = 600 px
    p.object.z_m = 1.4 * scale;
    p.object.amplitude_z_m = 0.6 * scale;
    p.object.amplitude_x_m = 0.15;
    p.object.amplitude_y_m = 0.1;
    p.object.pitch_rad = -0.15;
    p.object.roll_rad = 0.15;
  } else if (name == "perspective") {  // 50–70 degrees between the tag's normal and the ray
    p.object.pitch_rad = -60 * M_PI / 180;
    p.object.amplitude_pitch_rad = 10 * M_PI / 180;
    p.object.roll_rad = 0.05;
    p.object.amplitude_roll_rad = 0.05;
    p.object.z_m = 0.35 * scale;
    p.object.amplitude_x_m = 0.04 * scale;
    p.object.amplitude_y_m = 0.03 * scale;
  } else if (name == "finger_beside") {  // in the quiet zone, a tenth of a side from the border
    p.effects.finger_width_sides = 1.2;
    p.effects.finger_overlap = -0.1;
  } else if (name == "finger_over") {  // over the right tenth of the tag
    p.effects.finger_width_sides = 1.2;
    p.effects.finger_overlap = 0.1;
  } else if (name == "real_camera") {  // all at once, at moderate levels
    p.blur_sigma_px = 0.8;
    p.effects.motion_blur_px = 3;
    p.noise_sigma = 5;
    p.effects.jpeg_quality = 75;
    p.effects.vignetting = 0.3;
    p.effects.light_gradient = 0.3;
    p.object.z_m = 0.8 * scale;
  } else {
    throw std::invalid_argument("unknown marker condition " + name);
  }
  ValidateParams(p);
  CameraSimModel model(p);
  MarkerTestSet set;
  set.name = name;
  set.dictionary = p.marker_dictionary;
  set.camera = model.camera(0);
  for (int i = 0; i < frames; ++i) {
    const double t = i / p.rate_hz;
    LabelledFrame frame;
    CameraTruth truth;
    model.Render(0, model.PosesAt(t), t, i, frame.gray, truth);
    for (int m = 0; m < truth.marker_count; ++m) {
      const CameraTruth::Marker& tm = truth.markers[static_cast<std::size_t>(m)];
      if (!tm.visible) continue;
      TruthMarker out;
      out.id = tm.id;
      for (std::size_t k = 0; k < 4; ++k) {
        out.corners[k] = cv::Point2f(static_cast<float>(tm.corners_px[k].x()),
                                     static_cast<float>(tm.corners_px[k].y()));
      }
      out.has_pose = true;
      out.X_CM = tm.X_CM.ToIsometry();
      out.size_m = tm.size_m;
      frame.markers.push_back(out);
    }
    set.frames.push_back(std::move(frame));
  }
  return set;
}

std::vector<MarkerTestSet> PhotoSets(const std::string& dir) {
  std::vector<MarkerTestSet> sets;
  std::ifstream in(dir + "/expected_corners.csv");
  if (!in) return sets;
  std::map<std::string, MarkerTestSet> by_image;
  std::vector<std::string> order;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.find("DIAMOND") != std::string::npos) continue;
    std::stringstream s(line);
    std::string image, dictionary, field;
    std::getline(s, image, ',');
    std::getline(s, dictionary, ',');
    std::getline(s, field, ',');
    TruthMarker m;
    m.id = std::stoi(field);
    for (cv::Point2f& c : m.corners) {
      std::getline(s, field, ',');
      c.x = std::stof(field);
      std::getline(s, field, ',');
      c.y = std::stof(field);
    }
    if (!by_image.contains(image)) {
      order.push_back(image);
      MarkerTestSet& set = by_image[image];
      set.name = "photo " + image;
      set.dictionary = dictionary == "tutorial_dict.yml" ? dir + "/" + dictionary : dictionary;
      set.frames.push_back({cv::imread(dir + "/" + image, cv::IMREAD_GRAYSCALE), {}});
      set.camera = CameraModel::Pinhole(set.frames[0].gray.cols, set.frames[0].gray.rows, 628);
    }
    by_image[image].frames[0].markers.push_back(m);
  }
  for (const std::string& image : order) sets.push_back(std::move(by_image[image]));
  return sets;
}

cv::Mat ClutterFrame(int width, int height, int seed) {
  cv::RNG rng(static_cast<std::uint64_t>(seed) * 7919 + 17);
  cv::Mat image(height, width, CV_8UC1, cv::Scalar(rng.uniform(60, 200)));
  const auto point = [&] { return cv::Point(rng.uniform(0, width), rng.uniform(0, height)); };
  const auto level = [&] { return cv::Scalar(rng.uniform(0, 256)); };
  for (int i = 0; i < 12; ++i) {  // dark and light boxes, some rotated, some nested
    const cv::RotatedRect box(cv::Point2f(point()),
                              cv::Size2f(static_cast<float>(rng.uniform(8, width / 4)),
                                         static_cast<float>(rng.uniform(8, height / 4))),
                              static_cast<float>(rng.uniform(0, 90)));
    cv::Point2f p[4];
    box.points(p);
    std::vector<cv::Point> poly(p, p + 4);
    cv::fillConvexPoly(image, poly, rng.uniform(0, 2) != 0 ? cv::Scalar(15) : cv::Scalar(235));
    if (rng.uniform(0, 3) == 0) {  // an inner square of the other colour, like a tag's
      const cv::RotatedRect inner(box.center, box.size * 0.6f, box.angle);
      inner.points(p);
      std::vector<cv::Point> q(p, p + 4);
      cv::fillConvexPoly(image, q, level());
    }
  }
  for (int i = 0; i < 2; ++i) {  // checkerboards
    const int cell = rng.uniform(4, 16), n = rng.uniform(3, 8);
    const cv::Point origin = point();
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) {
        if ((r + c) % 2 != 0) continue;
        cv::rectangle(image, cv::Rect(origin.x + c * cell, origin.y + r * cell, cell, cell),
                      cv::Scalar(20), cv::FILLED);
      }
    }
  }
  for (int i = 0; i < 10; ++i) cv::line(image, point(), point(), level(), rng.uniform(1, 6));
  for (int i = 0; i < 6; ++i) cv::circle(image, point(), rng.uniform(3, 40), level(), cv::FILLED);
  for (int i = 0; i < 4; ++i) {
    cv::putText(image, "vtpipe 19 #", point(), cv::FONT_HERSHEY_SIMPLEX, rng.uniform(0.4, 2.0),
                level(), rng.uniform(1, 4));
  }
  cv::Mat noise(height, width, CV_16SC1);
  rng.fill(noise, cv::RNG::NORMAL, 0, rng.uniform(1, 8));
  cv::Mat noisy;
  image.convertTo(noisy, CV_16SC1);
  noisy += noise;
  noisy.convertTo(image, CV_8UC1);
  const double sigma = rng.uniform(0.0, 1.5);
  if (sigma > 0.3) cv::GaussianBlur(image, image, cv::Size(), sigma);
  return image;
}

const char* MethodName(MarkerMethod method) {
  switch (method) {
    case MarkerMethod::kAprilTagD1:
      return "libapriltag d1";
    case MarkerMethod::kAprilTagD2:
      return "libapriltag d2";
    case MarkerMethod::kOpenCvAruco:
      return "OpenCV aruco";
    case MarkerMethod::kVtpAruco:
      return "vtp aruco (old default)";
    case MarkerMethod::kVtpDefault:
      return "vtp default";
  }
  return "?";
}

namespace {

/// A detector (and for the vtp paths a tracker) as `method` runs it.
struct MethodRunner {
  MethodRunner(MarkerMethod method, const std::string& dictionary) {
    MarkerDetectorOptions options;
    options.dictionary = dictionary;
    if (method == MarkerMethod::kVtpAruco || method == MarkerMethod::kVtpDefault) {
      MarkerPoseParams params;
      params.dictionary = dictionary;
      if (method == MarkerMethod::kVtpAruco) params.detector = "aruco";
      detector = std::make_unique<MarkerDetector>(DetectorOptionsFor(params));
      tracker = std::make_unique<MarkerTracker>(*detector, TrackerOptionsFor(params));
      return;
    }
    options.refinement.method = CornerRefinement::kNone;
    options.backend =
        method == MarkerMethod::kOpenCvAruco ? MarkerBackend::kAruco : MarkerBackend::kAprilTag;
    options.apriltag_quad_decimate = method == MarkerMethod::kAprilTagD2 ? 2 : 1;
    options.apriltag_refine_edges = true;
    detector = std::make_unique<MarkerDetector>(options);
  }
  void Detect(const cv::Mat& gray, std::vector<DetectedMarker>& out) {
    out.clear();
    if (tracker != nullptr) {
      tracker->Detect(gray, out);
    } else {
      detector->Detect(gray, cv::Rect(), out);
    }
  }
  std::unique_ptr<MarkerDetector> detector;
  std::unique_ptr<MarkerTracker> tracker;
};

double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

bool Matches(const DetectedMarker& d, const TruthMarker& t) {
  if (d.id != t.id) return false;
  for (std::size_t k = 0; k < 4; ++k) {
    if (cv::norm(d.corners[k] - t.corners[k]) > kFoundWithinPx) return false;
  }
  return true;
}

double TranslationError(const DetectedMarker& d, const TruthMarker& t, const CameraModel& camera) {
  const float h = static_cast<float>(t.size_m / 2);
  const std::vector<cv::Point3f> object{{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  const std::vector<cv::Point2f> image(d.corners.begin(), d.corners.end());
  cv::Vec3d rvec, tvec;
  cv::solvePnP(object, image, camera.CameraMatrix(), camera.DistortionCoefficients(), rvec, tvec,
               false, cv::SOLVEPNP_IPPE_SQUARE);
  return (Eigen::Vector3d(tvec[0], tvec[1], tvec[2]) - t.X_CM.translation()).norm();
}

}  // namespace

MethodScore Score(const MarkerTestSet& set, MarkerMethod method) {
  MethodRunner runner(method, set.dictionary);
  MethodScore score;
  std::vector<double> errors;
  std::vector<DetectedMarker> found;
  double cpu_ms = 0;
  for (const LabelledFrame& frame : set.frames) {
    const double start_ms = ThreadCpuMs();
    runner.Detect(frame.gray, found);
    cpu_ms += ThreadCpuMs() - start_ms;
    score.markers += static_cast<int>(frame.markers.size());
    for (const TruthMarker& t : frame.markers) {
      const auto it = std::find_if(found.begin(), found.end(),
                                   [&](const DetectedMarker& d) { return Matches(d, t); });
      if (it == found.end()) continue;
      ++score.found;
      if (t.has_pose) errors.push_back(TranslationError(*it, t, set.camera));
    }
    for (const DetectedMarker& d : found) {
      score.wrong += std::none_of(frame.markers.begin(), frame.markers.end(),
                                  [&](const TruthMarker& t) { return Matches(d, t); });
    }
  }
  score.cpu_ms_per_frame = set.frames.empty() ? 0 : cpu_ms / static_cast<double>(set.frames.size());
  if (!errors.empty()) {
    std::nth_element(errors.begin(),
                     errors.begin() + static_cast<std::ptrdiff_t>(errors.size() / 2), errors.end());
    score.median_translation_error_m = errors[errors.size() / 2];
  }
  return score;
}

}  // namespace vtp::testing
