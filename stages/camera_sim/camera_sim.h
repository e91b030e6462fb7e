#pragma once
/// @file
/// CameraSim: one or two simulated pinhole cameras looking at a planar fiducial marker on
/// an object and at textured patches (fingertips, the object's end), all moving along
/// scripted trajectories, with exact ground truth. Deterministic per seed.
///
/// Each frame is rendered by inverse mapping with area integration (scene_renderer.h),
/// so the marker's corners and the patches sit in the image where the truth says, to a
/// small fraction of a pixel; then blur, illumination change and Gaussian noise. Images
/// are pooled (stages/vision/image_pool.h): no allocation per frame; when every slot is
/// held downstream the frame is dropped and counted (dropped_frames()).
///
/// Ports: out `frames` (CameraFrame), `truth` (CameraTruth); with stereo also
/// `frames_right` and `truth_right`. The pure model is CameraSimModel.
///
///   camera:
///     kind: CameraSim
///     params: {rate_hz: 30, focal_length_px: 600, marker_dictionary: DICT_APRILTAG_36h11,
///              marker_id: 3, marker_size_m: 0.04, object_z_m: 0.5,
///              object_motion: sinusoidal, object_amplitude_x_m: 0.05, object_period_s: 4,
///              patch_1_name: object_end, patch_1_x_m: 0.06, noise_sigma: 2}

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>

#include "pipeline/stage.h"
#include "stages/camera_sim/camera_sim_model.h"
#include "stages/camera_sim/camera_sim_params.h"
#include "stages/camera_sim/camera_truth.h"
#include "stages/vision/camera_frame.h"
#include "stages/vision/image_pool.h"

namespace vtp {

class CameraSim final : public StageOf<CameraSim> {
 public:
  using Params = CameraSimParams;
  static constexpr std::string_view kKind = "CameraSim";
  static constexpr std::string_view kDoc =
      "simulated mono or stereo pinhole camera: fiducial marker and textured patches on "
      "scripted trajectories, noise, blur, illumination; exact ground truth";

  explicit CameraSim(const Params& p);
  std::int64_t period_ns() const override { return period_ns_; }
  /// Builds the model (reads camera_file) and the image pools. @throws ConfigError.
  void Start() override;
  void Process() override;

  /// The model (after Start).
  const CameraSimModel& model() const { return *model_; }
  /// Frames not emitted because the camera's pool was exhausted.
  std::uint64_t dropped_frames() const { return dropped_frames_.load(std::memory_order_relaxed); }
  /// The image pool of camera k (after Start).
  const ImagePool& pool(int k) const { return *pools_[static_cast<std::size_t>(k)]; }

  OutputPort<CameraFrame> frames{*this, "frames"};
  OutputPort<CameraTruth> truth{*this, "truth"};
  OutputPort<CameraFrame> frames_right{*this, "frames_right"};
  OutputPort<CameraTruth> truth_right{*this, "truth_right"};

 private:
  Params params_;
  std::int64_t period_ns_;
  std::optional<CameraSimModel> model_;
  std::shared_ptr<ImagePool> pools_[2];
  std::int64_t start_ns_ = -1;
  std::int64_t index_ = 0;
  std::atomic<std::uint64_t> dropped_frames_{0};
  CameraTruth truth_;
};

}  // namespace vtp
