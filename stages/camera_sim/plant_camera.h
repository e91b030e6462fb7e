#pragma once
/// @file
/// PlantCamera: CameraSim's renderer driven by PlantSim — the stereo (or mono) camera of
/// the closed loop. Each `every`-th PlantTruth it renders the object (its marker and
/// object-attached patches, e.g. the target on the tube's end) at the plant's X_WO and
/// the camera-attached patches (the fingertip patches) carried by the tool T: a patch's
/// trajectory x, y, z are then an offset in T, its plane facing the left camera. The
/// left camera sits at X_WC (`camera_xyz_m`, `camera_quat_wxyz`) in the plant's world.
/// Every CameraSim parameter applies (intrinsics, stereo baseline and vergence, noise,
/// blur, textures); `rate_hz` is unused (the plant's steps pace it).
///
/// Ports: in `truth` (PlantTruth, queue); out `frames`, `frames_right` (CameraFrame,
/// pooled), `truth`, `truth_right` (CameraTruth: poses in the left camera's frame).
///
///   camera:
///     kind: PlantCamera
///     params: {every: 8, stereo: true, camera_xyz_m: "-0.3 0 0.25",
///              camera_quat_wxyz: "...", patch_1_name: target, patch_1_z_m: 0.05,
///              patch_2_name: finger_left, patch_2_attach: camera, patch_2_y_m: 0.025}

#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Geometry>

#include "pipeline/params.h"
#include "pipeline/stage.h"
#include "stages/camera_sim/camera_sim_model.h"
#include "stages/camera_sim/camera_sim_params.h"
#include "stages/camera_sim/camera_truth.h"
#include "stages/plant/plant_types.h"
#include "stages/vision/camera_frame.h"
#include "stages/vision/image_pool.h"

namespace vtp {

struct PlantCameraParams {
  CameraSimParams camera;
  int every = 8;
  std::string camera_xyz_m = "-0.3 0 0.25";
  std::string camera_quat_wxyz = "1 0 0 0";

  template <class V>
  void Visit(V& v) {
    camera.Visit(v);
    v("every", every, "render every N-th plant step (8 at 250 Hz: 31 Hz)").AtLeast(1);
    v("camera_xyz_m", camera_xyz_m, "X_WC of the left camera in the plant's world, \"x y z\"");
    v("camera_quat_wxyz", camera_quat_wxyz, "its rotation, unit quaternion \"w x y z\"");
  }
  /// The camera's Check, and X_WC parses (camera_xyz_m, camera_quat_wxyz).
  void Check(ParamCheck& c) const;
  Eigen::Isometry3d X_WC() const;
};

class PlantCamera final : public StageOf<PlantCamera> {
 public:
  using Params = PlantCameraParams;
  static constexpr std::string_view kKind = "PlantCamera";
  static constexpr std::string_view kDoc =
      "CameraSim driven by PlantSim: the object at the plant's pose, fingertip patches on "
      "the tool; mono or stereo, exact truth";

  explicit PlantCamera(const Params& p);
  /// Builds the model and the image pools. @throws ConfigError.
  void Start() override;
  void Process() override;

  InputPort<PlantTruth> truth_in{*this, "truth"};
  OutputPort<CameraFrame> frames{*this, "frames"};
  OutputPort<CameraTruth> truth{*this, "truth"};
  OutputPort<CameraFrame> frames_right{*this, "frames_right"};
  OutputPort<CameraTruth> truth_right{*this, "truth_right"};

 private:
  void Render(const PlantTruth& t, std::int64_t origin_ns);

  Params p_;
  Eigen::Isometry3d X_CW_;  ///< plant world in the left camera's frame
  std::optional<CameraSimModel> model_;
  std::shared_ptr<ImagePool> pools_[2];
  Message<PlantTruth> in_;
  std::int64_t steps_ = 0;
  std::int64_t index_ = 0;
  CameraTruth camera_truth_;
};

}  // namespace vtp
