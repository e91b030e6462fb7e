#include "stages/camera_sim/camera_sim.h"

#include <cmath>

#include "pipeline/check.h"

namespace vtp {

CameraSim::CameraSim(const Params& p)
    : params_(p), period_ns_(static_cast<std::int64_t>(std::llround(1e9 / p.rate_hz))) {}

void CameraSim::Start() {
  model_.emplace(params_);
  for (int k = 0; k < model_->camera_count(); ++k) {
    const CameraModel& camera = model_->camera(k);
    pools_[k] =
        ImagePool::Create({camera.width, camera.height, params_.color ? 3 : 1}, params_.pool_slots);
  }
}

void CameraSim::Process() {
  VTP_CHECK(model_.has_value());  // Start ran
  const std::int64_t now = NowNs();
  if (start_ns_ < 0) start_ns_ = now;
  const double t_s = static_cast<double>(now - start_ns_) * 1e-9;
  const CameraSimModel::ScenePoses poses = model_->PosesAt(t_s);
  const std::int64_t index = index_++;
  for (int k = 0; k < model_->camera_count(); ++k) {
    CameraFrame frame;
    frame.image = pools_[k]->Acquire();
    if (frame.image.empty()) {
      dropped_frames_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    cv::Mat view = frame.image.MutableView();
    const std::uint8_t* data = view.data;
    model_->Render(k, poses, t_s, index, view, truth_);
    VTP_CHECK(view.data == data);  // rendered in place, not reallocated
    frame.camera_id = model_->camera_id(k);
    frame.capture_ns = now;
    frame.index = index;
    frame.intrinsics = model_->camera(k);
    (k == 0 ? frames : frames_right).Emit(std::move(frame), now);
    (k == 0 ? truth : truth_right).Emit(truth_, now);
  }
}

}  // namespace vtp
