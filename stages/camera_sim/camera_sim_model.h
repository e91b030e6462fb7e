#pragma once
/// @file
/// CameraSimModel: the pure simulator behind CameraSim (no ports, no pool), which tests
/// and benchmarks drive directly.
///
/// The world frame W is the left camera's frame. PosesAt(t) evaluates the scripted
/// trajectories; Render draws one camera's 8-bit image and its CameraTruth for any
/// scene poses (a test may move a patch by a commanded twist instead of a script).
/// Image formation: render (scene_renderer.h), then blur, then illumination
/// (gain(t)·I + offset(t)), then Gaussian noise, then rounding to 8 bits. Noise comes
/// from a generator seeded by (seed, camera, frame index), so any frame can be
/// re-rendered alone and comes out bit-identical.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "stages/camera_sim/camera_sim_params.h"
#include "stages/camera_sim/camera_truth.h"
#include "stages/camera_sim/scene_renderer.h"
#include "stages/vision/camera_model.h"

namespace vtp {
/// `calibrated` as the mismatch says the real camera is (CameraSimParams::mismatch).
CameraModel MismatchedCamera(const CameraModel& calibrated, const CameraMismatch& mismatch);
}  // namespace vtp

namespace vtp {

class CameraSimModel {
 public:
  /// Where the bodies are at one instant, in the world (= left camera) frame.
  struct ScenePoses {
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    std::array<Eigen::Isometry3d, CameraTruth::kMaxPatches> X_WP{};
  };

  /// Builds textures and renderers; reads camera_file. `params` must have passed ValidateParams.
  /// @throws ConfigError for an unreadable camera file or a camera without an image size.
  explicit CameraSimModel(const CameraSimParams& params);

  int camera_count() const { return static_cast<int>(cameras_.size()); }
  /// The intrinsics camera k's frames carry: its calibration.
  const CameraModel& camera(int k) const { return cameras_[static_cast<std::size_t>(k)]; }
  /// The camera that renders camera k's images: camera(k) but for params().mismatch.
  /// CameraTruth's pixel positions (corners, centres, homographies) are through it.
  const CameraModel& true_camera(int k) const { return true_cameras_[static_cast<std::size_t>(k)]; }
  const Eigen::Isometry3d& X_WC(int k) const { return X_WC_[static_cast<std::size_t>(k)]; }
  std::uint32_t camera_id(int k) const;
  int patch_count() const { return static_cast<int>(patch_slots_.size()); }
  int marker_count() const { return static_cast<int>(marker_ids_.size()); }
  /// The configuration this model was built from.
  const CameraSimParams& params() const { return params_; }

  /// The scripted poses at scene time t_s.
  ScenePoses PosesAt(double t_s) const;
  /// The poses of a scene driven from outside (PlantCamera): the object at X_WO, its
  /// patches on their trajectories in it, and each camera-attached patch carried by
  /// X_W_anchor instead of the camera: its position is X_W_anchor · (x, y, z) of its
  /// trajectory, its plane still facing the left camera (a billboard). W = left camera.
  ScenePoses PosesWith(const Eigen::Isometry3d& X_WO, const Eigen::Isometry3d& X_W_anchor,
                       double t_s) const;

  /// Renders camera k: `image` gets its 8-bit picture (CV_8UC1, or CV_8UC3 with color;
  /// written in place when it already has that size and type, as a pooled view does).
  void Render(int k, const ScenePoses& poses, double t_s, std::int64_t index, cv::Mat& image,
              CameraTruth& truth);
  /// The truth alone (no pixels).
  void Truth(int k, const ScenePoses& poses, double t_s, std::int64_t index,
             CameraTruth& truth) const;

 private:
  Eigen::Isometry3d PatchPose(std::size_t slot, const Eigen::Isometry3d& X_WO, double t_s) const;
  void PostProcess(int k, double t_s, std::int64_t index, const CameraTruth& truth, cv::Mat& image);

  CameraSimParams params_;
  std::vector<CameraModel> cameras_;
  std::vector<CameraModel> true_cameras_;
  std::vector<Eigen::Isometry3d> X_WC_;
  std::vector<SceneRenderer> renderers_;
  /// Planes: markers first, then patches, in the order of their parameter slots.
  std::vector<ScenePlane> planes_;
  std::vector<Eigen::Isometry3d> X_OM_;  ///< the markers' black squares in the object frame
  std::vector<int> marker_ids_;
  std::vector<double> marker_sizes_m_;
  std::vector<double> marker_plane_sizes_m_;  ///< with the quiet zone
  std::vector<std::size_t> patch_slots_;      ///< parameter slot of each active patch
  /// Per camera: frame-0 pinhole map plane → pixel (K·[r1 r2 t]) of each active patch.
  std::vector<std::vector<Eigen::Matrix3d>> first_plane_to_pixel_;
  // Scratch, sized once.
  std::vector<Eigen::Isometry3d> X_CP_scratch_;
  cv::Mat rendered_, blurred_, noise_, grey8_;
  std::vector<float> blur_kernel_;
};

}  // namespace vtp
