#pragma once
/// @file
/// Parameters of CameraSim (stages/camera_sim/camera_sim.h). One struct, so the YAML reader,
/// `vtpipe stages` and the model read the same names, defaults and docs.

#include <array>
#include <cmath>
#include <cstdint>
#include <string>

#include <opencv2/aruco.hpp>

#include "pipeline/params.h"
#include "stages/camera_sim/camera_effects.h"
#include "stages/camera_sim/camera_truth.h"
#include "stages/camera_sim/scene_trajectory.h"
#include "stages/vision/aruco_dictionary.h"

namespace vtp {

/// A second marker on the object (the first is marker_*); off while id < 0.
struct ExtraMarkerParams {
  int id = -1;
  double size_m = 0.04;
  double x_m = 0.06;  ///< centre in the object frame, on the object's plane
  double y_m = 0;
  double z_m = 0;      ///< height above the object's z = 0 plane (e.g. a top cap)
  double yaw_rad = 0;  ///< about the object's z axis
};

/// A textured patch (a fingertip, the object's end); off while `name` is empty.
struct PatchParams {
  std::string name;
  std::string texture = "random";  ///< random | checker
  double size_m = 0.02;            ///< side of the square patch
  int texels = 24;                 ///< random: texels across; checker: squares across
  std::string attach =
      "object";  ///< object: trajectory in the object frame; camera: in the left camera's
  TrajectoryParams trajectory;
};

/// How the camera that renders differs from its calibration (CameraSimParams::mismatch).
struct CameraMismatch {
  double focal_error = 0;  ///< relative, e.g. 0.01: the true focal length 1 % longer
  double cx_error_px = 0;
  double cy_error_px = 0;
  double k1_error = 0;  ///< the true k1 minus the calibration's

  bool any() const {
    return focal_error != 0 || cx_error_px != 0 || cy_error_px != 0 || k1_error != 0;
  }
};

struct CameraSimParams {
  // ---- camera ----
  std::string camera_file;  ///< OpenCV calibration YAML; empty: the intrinsics below
  std::string camera_name = "sim";
  int camera_id = 0;
  int width_px = 640;
  int height_px = 480;
  double focal_length_px = 600;
  double cx_px = -1;  ///< −1: (width − 1) / 2
  double cy_px = -1;
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  /// Model mismatch: the images are rendered through a camera that differs from the
  /// intrinsics the frames carry (the calibration the pipeline is given, above or in
  /// camera_file): fx, fy × (1 + focal_error), the principal point moved by
  /// (cx_error_px, cy_error_px), k1 + k1_error. All 0 by default: no mismatch.
  CameraMismatch mismatch;
  bool stereo = false;
  double stereo_baseline_m = 0.1;
  double stereo_vergence_rad = 0;
  double rate_hz = 30;
  std::int64_t seed = 1;
  int supersample = 4;
  bool color = false;
  int pool_slots = 32;
  // ---- image formation ----
  double background_level = 100;
  double noise_sigma = 2;
  double blur_sigma_px = 0;
  double gain = 1;
  double offset = 0;
  double gain_amplitude = 0;
  double offset_amplitude = 0;
  double illumination_period_s = 4;
  CameraEffects effects;  ///< vignetting, gradient, motion blur, JPEG, a finger
  // ---- object and markers ----
  TrajectoryParams object = [] {
    TrajectoryParams t;
    t.z_m = 0.5;
    return t;
  }();
  std::string marker_dictionary = "DICT_APRILTAG_36h11";
  int marker_id = 0;
  double marker_size_m = 0.04;
  int marker_quiet_zone_cells = 2;
  double marker_x_m = 0;
  double marker_y_m = 0;
  double marker_z_m = 0;
  double marker_yaw_rad = 0;
  ExtraMarkerParams marker_2;
  // ---- patches ----
  std::array<PatchParams, CameraTruth::kMaxPatches> patches = [] {
    std::array<PatchParams, CameraTruth::kMaxPatches> p{};
    p[0].name = "object_end";
    p[0].trajectory.x_m = 0.06;
    return p;
  }();

  template <class V>
  void Visit(V& v) {
    const auto finite = [](double x) { return std::isfinite(x); };
    v("camera_file", camera_file,
      "OpenCV calibration YAML (camera_matrix, distortion_coefficients, image_width, "
      "image_height); empty: width_px ... k3 below");
    v("camera_name", camera_name, "intrinsics name in CameraFrame (the right camera adds _right)")
        .Satisfies("at most 24 characters", [](const std::string& s) { return s.size() <= 24; });
    v("camera_id", camera_id, "CameraFrame.camera_id of the left camera (the right is + 1)")
        .InRange(0, 999'999);
    v("width_px", width_px, "image width (without camera_file, or if the file has none)")
        .InRange(16, 8192);
    v("height_px", height_px, "image height").InRange(16, 8192);
    v("focal_length_px", focal_length_px, "fx = fy (without camera_file)").Positive();
    v("cx_px", cx_px, "principal point x; -1: (width - 1) / 2")
        .Satisfies("-1 (centre) or inside the image, in [0, width_px)", [this](double c) {
          return c == -1 || (std::isfinite(c) && c >= 0 && c < width_px);
        });
    v("cy_px", cy_px, "principal point y; -1: (height - 1) / 2")
        .Satisfies("-1 (centre) or inside the image, in [0, height_px)", [this](double c) {
          return c == -1 || (std::isfinite(c) && c >= 0 && c < height_px);
        });
    v("k1", k1, "radial distortion (OpenCV's model)").Above(-10).Below(10);
    v("k2", k2, "radial distortion").Above(-10).Below(10);
    v("p1", p1, "tangential distortion").Above(-10).Below(10);
    v("p2", p2, "tangential distortion").Above(-10).Below(10);
    v("k3", k3, "radial distortion").Above(-10).Below(10);
    v("mismatch_focal_error", mismatch.focal_error,
      "render with fx, fy x (1 + this) while the frames carry the calibration; 0: none")
        .Above(-0.5)
        .Below(0.5);
    v("mismatch_cx_error_px", mismatch.cx_error_px,
      "render with the principal point's x moved by this; 0: none")
        .Above(-100)
        .Below(100);
    v("mismatch_cy_error_px", mismatch.cy_error_px,
      "render with the principal point's y moved by this; 0: none")
        .Above(-100)
        .Below(100);
    v("mismatch_k1_error", mismatch.k1_error,
      "render with k1 + this (a residual the calibration missed); 0: none")
        .Above(-1)
        .Below(1);
    v("stereo", stereo, "render a second (right) camera on frames_right / truth_right");
    v("stereo_baseline_m", stereo_baseline_m, "right camera's origin along the left camera's +x")
        .Finite()
        .Satisfies("nonzero (|stereo_baseline_m| > 1e-6 m) with stereo: true",
                   [this](double b) { return !stereo || std::abs(b) > 1e-6; });
    v("stereo_vergence_rad", stereo_vergence_rad,
      "toe-in: the right camera turns about its y axis toward the left camera's axis")
        .Satisfies("in (-pi/2, pi/2) rad",
                   [](double a) { return std::isfinite(a) && std::abs(a) < M_PI / 2; });
    v("rate_hz", rate_hz, "frame rate").Positive().AtMost(10000);
    v("seed", seed, "random seed (textures, noise): the same seed gives the same frames");
    v("supersample", supersample, "S x S subsamples per pixel (area integration)").InRange(1, 16);
    v("color", color, "emit BGR images (grey replicated) instead of 8-bit grey");
    v("pool_slots", pool_slots,
      "pooled images per camera: must cover every frame held in rings downstream")
        .InRange(2, 1024);
    v("background_level", background_level, "grey level where no plane is seen").InRange(0, 255);
    v("noise_sigma", noise_sigma, "standard deviation of Gaussian pixel noise, grey levels")
        .InRange(0, 100);
    v("blur_sigma_px", blur_sigma_px, "Gaussian blur (defocus) sigma; 0: none").InRange(0, 20);
    v("gain", gain, "illumination gain on the rendered grey levels").Positive().AtMost(10);
    v("offset", offset, "illumination offset, grey levels").Finite();
    v("gain_amplitude", gain_amplitude, "gain(t) = gain + gain_amplitude sin(2 pi t / period)")
        .Finite()
        .Satisfies("smaller than gain in magnitude (gain(t) stays > 0)",
                   [this](double a) { return std::abs(a) < gain; });
    v("offset_amplitude", offset_amplitude, "offset(t) likewise, grey levels").Finite();
    v("illumination_period_s", illumination_period_s, "period of the illumination change")
        .Positive();
    v("vignetting", effects.vignetting, "brightness lost at the image corners").InRange(0, 0.9);
    v("light_gradient", effects.light_gradient, "gain 1 - g at the left edge to 1 + g at the right")
        .InRange(0, 0.9);
    v("motion_blur_px", effects.motion_blur_px, "length of a linear motion streak; 0: none")
        .InRange(0, 100);
    v("motion_blur_angle_rad", effects.motion_blur_angle_rad, "direction of the streak").Finite();
    v("jpeg_quality", effects.jpeg_quality, "JPEG compression quality 1..100; 0: none")
        .InRange(0, 100);
    v("finger_overlap", effects.finger_overlap,
      "gripper finger's edge, in marker sides in from the marker's right side (< 0: beside it)")
        .InRange(-1, 1);
    v("finger_width_sides", effects.finger_width_sides,
      "gripper finger width, in marker sides; 0: no finger")
        .InRange(0, 10);
    v("finger_level", effects.finger_level, "finger grey level").InRange(0, 255);
    object.Visit(v, "object_", "object (in the left camera)");
    v("marker_dictionary", marker_dictionary,
      "cv::aruco predefined dictionary, e.g. DICT_APRILTAG_36h11, DICT_4X4_50")
        .Satisfies("one of: " + ArucoDictionaryNames(), [](const std::string& d) {
          cv::aruco::PREDEFINED_DICTIONARY_NAME dict;
          return ParseArucoDictionary(d, &dict);
        });
    v("marker_id", marker_id, "id of the marker on the object");  // rule: Check
    v("marker_size_m", marker_size_m, "side of the marker's black square").Positive().Below(10);
    v("marker_quiet_zone_cells", marker_quiet_zone_cells, "white margin around it, in cells")
        .InRange(0, 20);
    v("marker_x_m", marker_x_m, "marker centre in the object frame, x").Finite();
    v("marker_y_m", marker_y_m, "marker centre in the object frame, y").Finite();
    v("marker_z_m", marker_z_m, "marker centre in the object frame, z (its plane is z = this)")
        .Finite();
    v("marker_yaw_rad", marker_yaw_rad, "marker rotation about the object's z axis").Finite();
    // The second marker's rules hold only while it is on (marker_2_id >= 0).
    const auto marker_2_on = [this](auto ok) {
      return [this, ok](const auto& value) { return marker_2.id < 0 || ok(value); };
    };
    v("marker_2_id", marker_2.id, "a second marker on the object; -1: none")
        .Satisfies("different from marker_id", marker_2_on([this](int id) {
                     return id != marker_id;
                   }));  // and an id of the dictionary: Check
    v("marker_2_size_m", marker_2.size_m, "second marker: side")
        .Satisfies("finite and in (0, 10) m while marker_2_id >= 0",
                   marker_2_on([](double s) { return std::isfinite(s) && s > 0 && s < 10; }));
    v("marker_2_x_m", marker_2.x_m, "second marker: centre in the object frame, x")
        .Satisfies("finite while marker_2_id >= 0", marker_2_on(finite));
    v("marker_2_y_m", marker_2.y_m, "second marker: centre in the object frame, y")
        .Satisfies("finite while marker_2_id >= 0", marker_2_on(finite));
    v("marker_2_z_m", marker_2.z_m, "second marker: centre in the object frame, z")
        .Satisfies("finite while marker_2_id >= 0", marker_2_on(finite));
    v("marker_2_yaw_rad", marker_2.yaw_rad, "second marker: rotation about the object's z")
        .Satisfies("finite while marker_2_id >= 0", marker_2_on(finite));
    for (std::size_t k = 0; k < patches.size(); ++k) {
      const std::string prefix = "patch_" + std::to_string(k + 1) + "_";
      const std::string what = "patch " + std::to_string(k + 1);
      PatchParams& p = patches[k];
      // A patch's rules hold only while it has a name.
      const auto named = [this, k] { return !patches[k].name.empty(); };
      const auto when_named = [named](auto ok) {
        return [named, ok](const auto& value) { return !named() || ok(value); };
      };
      v(prefix + "name", p.name, what + ": name (empty: no patch)")
          .Satisfies("at most 31 characters",
                     [](const std::string& s) { return s.size() <= 31; });  // unique: Check
      v(prefix + "texture", p.texture, what + ": random | checker")
          .Satisfies("one of: random, checker", when_named([](const std::string& t) {
                       return t == "random" || t == "checker";
                     }));
      v(prefix + "size_m", p.size_m, what + ": side of the square")
          .Satisfies("finite and in (0, 10) m",
                     when_named([](double s) { return std::isfinite(s) && s > 0 && s < 10; }));
      v(prefix + "texels", p.texels, what + ": random: texels across; checker: squares across")
          .Satisfies("in [2, 1024]", when_named([](int t) { return t >= 2 && t <= 1024; }));
      v(prefix + "attach", p.attach,
        what + ": object (pose in the object frame, angles 0 = coplanar) | camera")
          .Satisfies("one of: object, camera", when_named([](const std::string& a) {
                       return a == "object" || a == "camera";
                     }));
      p.trajectory.Visit(v, prefix, what, named);
    }
  }
  /// The rules Visit cannot say: marker_id and marker_2_id are ids of marker_dictionary;
  /// no two patches have the same name.
  void Check(ParamCheck& c) const;
};

}  // namespace vtp
