#include "stages/camera_sim/plant_camera.h"

#include "pipeline/check.h"
#include "pipeline/config_error.h"
#include "stages/image_servo/image_servo.h"  // ParseCameraPose

namespace vtp {

void PlantCameraParams::Check(ParamCheck& c) const {
  camera.Check(c);
  c.Parses([this] { X_WC(); });
}

Eigen::Isometry3d PlantCameraParams::X_WC() const {
  return ParseCameraPose(camera_xyz_m, camera_quat_wxyz, "camera_xyz_m", "camera_quat_wxyz");
}

PlantCamera::PlantCamera(const Params& p) : p_(p) {
  ValidateParams(p_);
  X_CW_ = p_.X_WC().inverse();
}

void PlantCamera::Start() {
  model_.emplace(p_.camera);
  for (int k = 0; k < model_->camera_count(); ++k) {
    const CameraModel& camera = model_->camera(k);
    pools_[k] = ImagePool::Create({camera.width, camera.height, p_.camera.color ? 3 : 1},
                                  p_.camera.pool_slots);
  }
  steps_ = 0;
  index_ = 0;
}

void PlantCamera::Render(const PlantTruth& t, std::int64_t origin_ns) {
  const CameraSimModel::ScenePoses poses =
      model_->PosesWith(X_CW_ * t.X_WO.ToIsometry(), X_CW_ * t.X_WT.ToIsometry(), t.time_s);
  const std::int64_t index = index_++;
  for (int k = 0; k < model_->camera_count(); ++k) {
    CameraFrame frame;
    frame.image = pools_[k]->Acquire();
    if (frame.image.empty()) {
      CountBadInput();  // the pool is exhausted: a counted drop, never an allocation
      continue;
    }
    cv::Mat view = frame.image.MutableView();
    const std::uint8_t* data = view.data;
    model_->Render(k, poses, t.time_s, index, view, camera_truth_);
    VTP_CHECK(view.data == data);  // rendered in place
    frame.camera_id = model_->camera_id(k);
    frame.capture_ns = origin_ns;
    frame.index = index;
    frame.intrinsics = model_->camera(k);
    (k == 0 ? frames : frames_right).Emit(std::move(frame), origin_ns);
    (k == 0 ? truth : truth_right).Emit(camera_truth_, origin_ns);
  }
}

void PlantCamera::Process() {
  VTP_CHECK(model_.has_value());  // Start ran
  // At most one render per call: the executor checks the outputs' room before each
  // call, so a backlog of plant states (a loaded machine) cannot overfill them.
  while (truth_in.Read(in_)) {
    if (steps_++ % p_.every == 0) {
      Render(in_.payload, in_.origin_ns);
      return;
    }
  }
}

}  // namespace vtp
