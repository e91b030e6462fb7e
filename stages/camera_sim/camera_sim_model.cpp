#include "stages/camera_sim/camera_sim_model.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/check.h"
#include "pipeline/config_error.h"
#include "stages/camera_sim/scene_textures.h"
#include "stages/vision/aruco_dictionary.h"

namespace vtp {

namespace {

std::uint64_t Mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t x = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull + (a << 6) + (a >> 2));
  x ^= x >> 31;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 29;
  return x;
}

Eigen::Matrix3d PlaneToPixel(const CameraModel& camera, const Eigen::Isometry3d& X_CP) {
  Eigen::Matrix3d g;
  g.col(0) = X_CP.linear().col(0);
  g.col(1) = X_CP.linear().col(1);
  g.col(2) = X_CP.translation();
  return camera.K() * g;
}

bool Inside(const CameraModel& camera, const Eigen::Vector2d& uv) {
  return uv.x() >= -0.5 && uv.y() >= -0.5 && uv.x() <= camera.width - 0.5 &&
         uv.y() <= camera.height - 0.5;
}

/// Projects the corners of a square of side `size_m` centred in frame X_CP; true when
/// all are in front of the camera and in the image.
bool SquareCorners(const CameraModel& camera, const Eigen::Isometry3d& X_CP, double size_m,
                   std::array<Eigen::Vector2d, 4>& corners) {
  const double h = size_m / 2;
  const Eigen::Vector3d p_P[4] = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
  bool visible = true;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d p_C = X_CP * p_P[i];
    if (p_C.z() <= 1e-3) {
      corners[static_cast<std::size_t>(i)].setConstant(std::nan(""));
      visible = false;
      continue;
    }
    corners[static_cast<std::size_t>(i)] = camera.Project(p_C);
    visible = visible && Inside(camera, corners[static_cast<std::size_t>(i)]);
  }
  return visible;
}

}  // namespace

CameraModel MismatchedCamera(const CameraModel& calibrated, const CameraMismatch& mismatch) {
  CameraModel c = calibrated;
  c.fx *= 1 + mismatch.focal_error;
  c.fy *= 1 + mismatch.focal_error;
  c.cx += mismatch.cx_error_px;
  c.cy += mismatch.cy_error_px;
  c.distortion[0] += mismatch.k1_error;
  return c;
}

CameraSimModel::CameraSimModel(const CameraSimParams& params) : params_(params) {
  CameraModel left;
  if (!params.camera_file.empty()) {
    left = LoadCameraModel(params.camera_file, params.camera_name);
    if (left.width == 0) left.width = params.width_px;
    if (left.height == 0) left.height = params.height_px;
  } else {
    left = CameraModel::Pinhole(params.width_px, params.height_px, params.focal_length_px,
                                params.camera_name);
    if (params.cx_px >= 0) left.cx = params.cx_px;
    if (params.cy_px >= 0) left.cy = params.cy_px;
    left.distortion = {params.k1, params.k2, params.p1, params.p2, params.k3};
  }
  cameras_.push_back(left);
  X_WC_.push_back(Eigen::Isometry3d::Identity());
  if (params.stereo) {
    CameraModel right = left;
    right.name.assign(params.camera_name + "_right");
    cameras_.push_back(right);
    Eigen::Isometry3d X_WR = Eigen::Isometry3d::Identity();
    X_WR.translation() = Eigen::Vector3d(params.stereo_baseline_m, 0, 0);
    X_WR.linear() =
        Eigen::AngleAxisd(-params.stereo_vergence_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
    X_WC_.push_back(X_WR);
  }
  for (const CameraModel& camera : cameras_) {
    true_cameras_.push_back(MismatchedCamera(camera, params.mismatch));
    renderers_.emplace_back(true_cameras_.back(), params.supersample,
                            static_cast<float>(params.background_level));
  }

  // Markers.
  cv::aruco::PREDEFINED_DICTIONARY_NAME dict;
  VTP_CHECK(ParseArucoDictionary(params.marker_dictionary, &dict));
  const int cells = MarkerCells(dict);
  const auto add_marker = [&](int id, double size_m, double x_m, double y_m, double z_m,
                              double yaw_rad) {
    ScenePlane plane;
    plane.name = "marker_" + std::to_string(id);
    plane.texture = MarkerTexture(dict, id, params.marker_quiet_zone_cells);
    plane.width_m = plane.height_m = size_m * plane.texture.cols / cells;
    plane.nearest = true;
    planes_.push_back(plane);
    Eigen::Isometry3d X_OM = Eigen::Isometry3d::Identity();
    X_OM.translation() = Eigen::Vector3d(x_m, y_m, z_m);
    X_OM.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X_OM_.push_back(X_OM);
    marker_ids_.push_back(id);
    marker_sizes_m_.push_back(size_m);
    marker_plane_sizes_m_.push_back(plane.width_m);
  };
  add_marker(params.marker_id, params.marker_size_m, params.marker_x_m, params.marker_y_m,
             params.marker_z_m, params.marker_yaw_rad);
  if (params.marker_2.id >= 0) {
    add_marker(params.marker_2.id, params.marker_2.size_m, params.marker_2.x_m, params.marker_2.y_m,
               params.marker_2.z_m, params.marker_2.yaw_rad);
  }

  // Patches.
  for (std::size_t k = 0; k < params.patches.size(); ++k) {
    const PatchParams& p = params.patches[k];
    if (p.name.empty()) continue;
    ScenePlane plane;
    plane.name = p.name;
    if (p.texture == "checker") {
      plane.texture = CheckerTexture(p.texels, 70);
      plane.nearest = true;
    } else {
      plane.texture =
          RandomTexture(Mix(static_cast<std::uint64_t>(params.seed), k + 1), p.texels, 1.0, 50);
    }
    plane.width_m = plane.height_m = p.size_m;
    planes_.push_back(plane);
    patch_slots_.push_back(k);
  }

  // Frame-0 maps for the patch homographies.
  const ScenePoses first = PosesAt(0);
  for (std::size_t c = 0; c < cameras_.size(); ++c) {
    std::vector<Eigen::Matrix3d> maps;
    const Eigen::Isometry3d X_CW = X_WC_[c].inverse();
    for (std::size_t slot : patch_slots_) {
      maps.push_back(PlaneToPixel(true_cameras_[c], X_CW * first.X_WP[slot]));
    }
    first_plane_to_pixel_.push_back(std::move(maps));
  }

  // Scratch.
  X_CP_scratch_.resize(planes_.size());
  rendered_.create(left.height, left.width, CV_32FC1);
  blurred_.create(left.height, left.width, CV_32FC1);
  noise_.create(left.height, left.width, CV_32FC1);
  grey8_.create(left.height, left.width, CV_8UC1);
  if (params.blur_sigma_px > 0) {
    const int radius = std::max(1, static_cast<int>(std::ceil(3 * params.blur_sigma_px)));
    double total = 0;
    for (int i = -radius; i <= radius; ++i) {
      const double w = std::exp(-0.5 * i * i / (params.blur_sigma_px * params.blur_sigma_px));
      blur_kernel_.push_back(static_cast<float>(w));
      total += w;
    }
    for (float& w : blur_kernel_) w = static_cast<float>(w / total);
  }
}

std::uint32_t CameraSimModel::camera_id(int k) const {
  return static_cast<std::uint32_t>(params_.camera_id + k);
}

Eigen::Isometry3d CameraSimModel::PatchPose(std::size_t slot, const Eigen::Isometry3d& X_WO,
                                            double t_s) const {
  const PatchParams& p = params_.patches[slot];
  if (p.attach == "object") return X_WO * TrajectoryPose(p.trajectory, t_s, /*facing=*/false);
  return TrajectoryPose(p.trajectory, t_s, /*facing=*/true);
}

CameraSimModel::ScenePoses CameraSimModel::PosesAt(double t_s) const {
  ScenePoses poses;
  poses.X_WO = TrajectoryPose(params_.object, t_s);
  for (std::size_t slot : patch_slots_) poses.X_WP[slot] = PatchPose(slot, poses.X_WO, t_s);
  return poses;
}

CameraSimModel::ScenePoses CameraSimModel::PosesWith(const Eigen::Isometry3d& X_WO,
                                                     const Eigen::Isometry3d& X_W_anchor,
                                                     double t_s) const {
  ScenePoses poses;
  poses.X_WO = X_WO;
  for (std::size_t slot : patch_slots_) {
    Eigen::Isometry3d X_WP = PatchPose(slot, X_WO, t_s);
    if (params_.patches[slot].attach != "object") {
      X_WP.translation() = X_W_anchor * X_WP.translation();
    }
    poses.X_WP[slot] = X_WP;
  }
  return poses;
}

void CameraSimModel::Truth(int k, const ScenePoses& poses, double t_s, std::int64_t index,
                           CameraTruth& truth) const {
  const std::size_t c = static_cast<std::size_t>(k);
  const CameraModel& camera = true_cameras_[c];  // where things appear in the image
  const Eigen::Isometry3d X_CW = X_WC_[c].inverse();
  truth.camera_id = camera_id(k);
  truth.index = index;
  truth.time_s = t_s;
  truth.X_WC = Pose3::FromIsometry(X_WC_[c]);
  const Eigen::Isometry3d X_CO = X_CW * poses.X_WO;
  truth.X_CO = Pose3::FromIsometry(X_CO);
  truth.marker_count = static_cast<std::int32_t>(marker_ids_.size());
  for (std::size_t m = 0; m < marker_ids_.size(); ++m) {
    CameraTruth::Marker& out = truth.markers[m];
    const Eigen::Isometry3d X_CM = X_CO * X_OM_[m];
    out.id = marker_ids_[m];
    out.size_m = marker_sizes_m_[m];
    out.X_CM = Pose3::FromIsometry(X_CM);
    out.visible = SquareCorners(camera, X_CM, marker_sizes_m_[m], out.corners_px);
  }
  truth.patch_count = static_cast<std::int32_t>(patch_slots_.size());
  for (std::size_t i = 0; i < patch_slots_.size(); ++i) {
    const std::size_t slot = patch_slots_[i];
    CameraTruth::Patch& out = truth.patches[i];
    const Eigen::Isometry3d X_CP = X_CW * poses.X_WP[slot];
    out.name.assign(params_.patches[slot].name);
    out.size_m = params_.patches[slot].size_m;
    out.X_CP = Pose3::FromIsometry(X_CP);
    out.center_px = X_CP.translation().z() > 1e-3 ? camera.Project(X_CP.translation())
                                                  : Eigen::Vector2d::Constant(std::nan(""));
    out.visible = SquareCorners(camera, X_CP, out.size_m, out.corners_px);
    // x_t ~ (K G_t)(K G_0)^-1 x_0 on the patch plane.
    const Eigen::Matrix3d h = PlaneToPixel(camera, X_CP) * first_plane_to_pixel_[c][i].inverse();
    out.H_from_first = h / h(2, 2);
    const Eigen::Vector3d c0 =
        first_plane_to_pixel_[c][i].col(2) / first_plane_to_pixel_[c][i](2, 2);
    const Eigen::Vector3d hc = out.H_from_first * Eigen::Vector3d(c0.x(), c0.y(), 1);
    const Eigen::Vector2d ct = hc.head<2>() / hc.z();
    Eigen::Matrix2d a;
    for (int r = 0; r < 2; ++r) {
      for (int col = 0; col < 2; ++col) {
        a(r, col) = (out.H_from_first(r, col) - ct(r) * out.H_from_first(2, col)) / hc.z();
      }
    }
    out.affine_from_first.leftCols<2>() = a;
    out.affine_from_first.col(2) = ct - a * c0.head<2>();
  }
}

void CameraSimModel::Render(int k, const ScenePoses& poses, double t_s, std::int64_t index,
                            cv::Mat& image, CameraTruth& truth) {
  const std::size_t c = static_cast<std::size_t>(k);
  const Eigen::Isometry3d X_CW = X_WC_[c].inverse();
  const Eigen::Isometry3d X_CO = X_CW * poses.X_WO;
  std::size_t n = 0;
  for (const Eigen::Isometry3d& X_OM : X_OM_) X_CP_scratch_[n++] = X_CO * X_OM;
  for (std::size_t slot : patch_slots_) X_CP_scratch_[n++] = X_CW * poses.X_WP[slot];
  renderers_[c].Render(planes_, X_CP_scratch_, rendered_);
  Truth(k, poses, t_s, index, truth);
  PostProcess(k, t_s, index, truth, image);
}

void CameraSimModel::PostProcess(int k, double t_s, std::int64_t index, const CameraTruth& truth,
                                 cv::Mat& image) {
  const int rows = rendered_.rows, cols = rendered_.cols;
  if (truth.marker_count > 0 && truth.markers[0].X_CM.translation_m.z() > 0) {
    PaintFinger(params_.effects, truth.markers[0].corners_px, rendered_);
  }
  if (!blur_kernel_.empty()) {
    // Separable Gaussian, borders replicated, into preallocated buffers.
    const int radius = static_cast<int>(blur_kernel_.size() / 2);
    const float* w = blur_kernel_.data() + radius;
    for (int r = 0; r < rows; ++r) {
      const float* in = rendered_.ptr<float>(r);
      float* out = blurred_.ptr<float>(r);
      for (int x = 0; x < cols; ++x) {
        float s = 0;
        for (int i = -radius; i <= radius; ++i) s += w[i] * in[std::clamp(x + i, 0, cols - 1)];
        out[x] = s;
      }
    }
    for (int r = 0; r < rows; ++r) {
      float* out = rendered_.ptr<float>(r);
      for (int x = 0; x < cols; ++x) out[x] = 0;
      for (int i = -radius; i <= radius; ++i) {
        const float* in = blurred_.ptr<float>(std::clamp(r + i, 0, rows - 1));
        const float wi = w[i];
        for (int x = 0; x < cols; ++x) out[x] += wi * in[x];
      }
    }
  }
  ApplyLighting(params_.effects, rendered_);
  ApplyMotionBlur(params_.effects, rendered_, blurred_);
  const double phase = 2 * M_PI * t_s / params_.illumination_period_s;
  const float g = static_cast<float>(params_.gain + params_.gain_amplitude * std::sin(phase));
  const float o = static_cast<float>(params_.offset + params_.offset_amplitude * std::sin(phase));
  const bool noisy = params_.noise_sigma > 0;
  if (noisy) {
    cv::RNG rng(Mix(Mix(static_cast<std::uint64_t>(params_.seed), static_cast<std::uint64_t>(k)),
                    static_cast<std::uint64_t>(index)));
    rng.fill(noise_, cv::RNG::NORMAL, 0.0, params_.noise_sigma);
  }
  const int type = params_.color ? CV_8UC3 : CV_8UC1;
  if (image.rows != rows || image.cols != cols || image.type() != type)
    image.create(rows, cols, type);
  cv::Mat& grey = params_.color ? grey8_ : image;
  for (int r = 0; r < rows; ++r) {
    const float* in = rendered_.ptr<float>(r);
    const float* nz = noise_.ptr<float>(r);
    std::uint8_t* out = grey.ptr<std::uint8_t>(r);
    for (int x = 0; x < cols; ++x) {
      const float v = in[x] * g + o + (noisy ? nz[x] : 0.f);
      out[x] = cv::saturate_cast<std::uint8_t>(v);
    }
  }
  if (params_.color) {
    for (int r = 0; r < rows; ++r) {
      const std::uint8_t* in = grey8_.ptr<std::uint8_t>(r);
      std::uint8_t* out = image.ptr<std::uint8_t>(r);
      for (int x = 0; x < cols; ++x) out[3 * x] = out[3 * x + 1] = out[3 * x + 2] = in[x];
    }
  }
  ApplyJpeg(params_.effects, image);
}

}  // namespace vtp
