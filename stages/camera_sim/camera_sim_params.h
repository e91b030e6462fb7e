#pragma once
/// @file
/// Parameters of CameraSim (stages/camera_sim/camera_sim.h). One struct, so the YAML reader,
/// `vtpipe stages` and the model read the same names, defaults and docs.

#include <array>
#include <cstdint>
#include <string>

#include "stages/camera_sim/camera_truth.h"
#include "stages/camera_sim/scene_trajectory.h"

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
    v("camera_file", camera_file,
      "OpenCV calibration YAML (camera_matrix, distortion_coefficients, image_width, "
      "image_height); empty: width_px ... k3 below");
    v("camera_name", camera_name, "intrinsics name in CameraFrame (the right camera adds _right)");
    v("camera_id", camera_id, "CameraFrame.camera_id of the left camera (the right is + 1)");
    v("width_px", width_px, "image width (without camera_file, or if the file has none)");
    v("height_px", height_px, "image height");
    v("focal_length_px", focal_length_px, "fx = fy (without camera_file)");
    v("cx_px", cx_px, "principal point x; -1: (width - 1) / 2");
    v("cy_px", cy_px, "principal point y; -1: (height - 1) / 2");
    v("k1", k1, "radial distortion (OpenCV's model)");
    v("k2", k2, "radial distortion");
    v("p1", p1, "tangential distortion");
    v("p2", p2, "tangential distortion");
    v("k3", k3, "radial distortion");
    v("stereo", stereo, "render a second (right) camera on frames_right / truth_right");
    v("stereo_baseline_m", stereo_baseline_m, "right camera's origin along the left camera's +x");
    v("stereo_vergence_rad", stereo_vergence_rad,
      "toe-in: the right camera turns about its y axis toward the left camera's axis");
    v("rate_hz", rate_hz, "frame rate");
    v("seed", seed, "random seed (textures, noise): the same seed gives the same frames");
    v("supersample", supersample, "S x S subsamples per pixel (area integration)");
    v("color", color, "emit BGR images (grey replicated) instead of 8-bit grey");
    v("pool_slots", pool_slots,
      "pooled images per camera: must cover every frame held in rings downstream");
    v("background_level", background_level, "grey level where no plane is seen");
    v("noise_sigma", noise_sigma, "standard deviation of Gaussian pixel noise, grey levels");
    v("blur_sigma_px", blur_sigma_px, "Gaussian blur (defocus) sigma; 0: none");
    v("gain", gain, "illumination gain on the rendered grey levels");
    v("offset", offset, "illumination offset, grey levels");
    v("gain_amplitude", gain_amplitude, "gain(t) = gain + gain_amplitude sin(2 pi t / period)");
    v("offset_amplitude", offset_amplitude, "offset(t) likewise, grey levels");
    v("illumination_period_s", illumination_period_s, "period of the illumination change");
    object.Visit(v, "object_", "object (in the left camera)");
    v("marker_dictionary", marker_dictionary,
      "cv::aruco predefined dictionary, e.g. DICT_APRILTAG_36h11, DICT_4X4_50");
    v("marker_id", marker_id, "id of the marker on the object");
    v("marker_size_m", marker_size_m, "side of the marker's black square");
    v("marker_quiet_zone_cells", marker_quiet_zone_cells, "white margin around it, in cells");
    v("marker_x_m", marker_x_m, "marker centre in the object frame, x");
    v("marker_y_m", marker_y_m, "marker centre in the object frame, y");
    v("marker_z_m", marker_z_m, "marker centre in the object frame, z (its plane is z = this)");
    v("marker_yaw_rad", marker_yaw_rad, "marker rotation about the object's z axis");
    v("marker_2_id", marker_2.id, "a second marker on the object; -1: none");
    v("marker_2_size_m", marker_2.size_m, "second marker: side");
    v("marker_2_x_m", marker_2.x_m, "second marker: centre in the object frame, x");
    v("marker_2_y_m", marker_2.y_m, "second marker: centre in the object frame, y");
    v("marker_2_z_m", marker_2.z_m, "second marker: centre in the object frame, z");
    v("marker_2_yaw_rad", marker_2.yaw_rad, "second marker: rotation about the object's z");
    for (std::size_t k = 0; k < patches.size(); ++k) {
      const std::string prefix = "patch_" + std::to_string(k + 1) + "_";
      const std::string what = "patch " + std::to_string(k + 1);
      PatchParams& p = patches[k];
      v(prefix + "name", p.name, what + ": name (empty: no patch)");
      v(prefix + "texture", p.texture, what + ": random | checker");
      v(prefix + "size_m", p.size_m, what + ": side of the square");
      v(prefix + "texels", p.texels, what + ": random: texels across; checker: squares across");
      v(prefix + "attach", p.attach,
        what + ": object (pose in the object frame, angles 0 = coplanar) | camera");
      p.trajectory.Visit(v, prefix, what);
    }
  }
  void Validate() const;
};

}  // namespace vtp
