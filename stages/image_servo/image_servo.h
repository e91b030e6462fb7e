#pragma once
/// @file
/// ImageServo: point-to-point stereo visual servoing (the grasping paper) on the patches
/// an SsdTracker follows in each of two fixed cameras. The law is ImageServoLaw
/// (image_servo_law.h): e = [r1 − t1; r2 − t2], v = −λ J⁺_μ e, translation only.
///
/// Per camera i: the robot point r_i is the mean of the centres of the patches named in
/// `robot_patches` (one patch, or the two fingertips: their midpoint); the target t_i is
/// the centre of `target_patch`, or, when that is empty, the fixed pixel `target<i>_px`.
/// Both are image pixels (distorted, like tracked centres) and are undistorted with the
/// camera's model before the law sees them. Intrinsics come from `camera<i>_file`
/// (OpenCV calibration YAML), or, when it is empty, a pinhole of focal_length_px with the
/// principal point at the centre of a width_px × height_px image (CameraSim's defaults).
/// Camera poses X_WC: `camera<i>_xyz_m` ("x y z") and `camera<i>_quat_wxyz` ("w x y z").
///
/// Pairing: both inputs are queues. A message from each camera whose origin_ns (the
/// exposure time, carried from the camera frame) agree within pair_tolerance_s form a
/// stereo pair; the older of two that do not agree is dropped (unpaired_frames()). A
/// stereo CameraSim stamps both images alike, so every frame pairs; two free-running
/// cameras need a tolerance of about half a frame period, and the law then mixes images
/// up to that far apart.
///
/// Each pair emits one twist (V_WB_W: the robot point B's velocity in the world, linear
/// only) and one status. A pair in which a named patch is missing, not converged (with
/// require_converged) or not finite, or with no depth yet, emits a zero twist with
/// status.valid = false: a plant that samples the newest twist then stops rather than
/// keeps the last motion. Convergence (the switch from vision to touch): every axis of
/// the commanded velocity below converge_speed_m_s (0.5 mm/s) for converge_hold_s emits
/// ServoEvent kConverged once; kResumed if it then moves again. The error left at the
/// switch is about converge_speed_m_s / gain_per_s (0.25 mm at the defaults).
///
/// Ports: in `patches1`, `patches2` (TrackedPatches, cameras 1 and 2); out `twist`
/// (Twist), `status` (ServoStatus), `events` (ServoEvent).
///
///   servo:
///     kind: ImageServo
///     params: {robot_patches: "finger_left finger_right", target_patch: object_end,
///              camera2_xyz_m: "0.1 0 0", camera2_quat_wxyz: "0.9962 0 -0.0872 0",
///              gain_per_s: 2, max_speed_m_s: 0.05}

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/fixed_string.h"
#include "pipeline/params.h"
#include "pipeline/stage.h"
#include "stages/fusion/fusion_types.h"
#include "stages/image_servo/image_servo_law.h"
#include "stages/vision/camera_model.h"
#include "stages/vision/servo_types.h"
#include "stages/vision/vision_types.h"

namespace vtp {

struct ImageServoParams {
  std::string robot_patches = "robot";
  std::string target_patch;
  std::string target1_px = "319.5 239.5";
  std::string target2_px = "319.5 239.5";
  bool require_converged = true;
  std::string camera1_file;
  std::string camera2_file;
  double focal_length_px = 600;
  int width_px = 640;
  int height_px = 480;
  std::string camera1_xyz_m = "0 0 0";
  std::string camera1_quat_wxyz = "1 0 0 0";
  std::string camera2_xyz_m = "0.1 0 0";
  std::string camera2_quat_wxyz = "1 0 0 0";
  ImageServoLawParams law;
  double converge_speed_m_s = 0.0005;
  double converge_hold_s = 0.2;
  double pair_tolerance_s = 0.002;
  std::string body_frame = "robot_point";
  std::string world_frame = "world";

  template <class V>
  void Visit(V& v) {
    v("robot_patches", robot_patches,
      "patch names (space or comma separated) whose mean centre is the robot point r_i");
    v("target_patch", target_patch, "patch whose centre is the target t_i; empty: target<i>_px")
        .Satisfies("at most 31 characters", [](const std::string& s) {
          return s.size() <= FixedString<32>::kCapacity;
        });  // and not one of robot_patches: Check
    v("target1_px", target1_px, "fixed target in camera 1, \"u v\" image pixels");
    v("target2_px", target2_px, "fixed target in camera 2, \"u v\" image pixels");
    v("require_converged", require_converged, "use a patch only when its tracker converged");
    v("camera1_file", camera1_file, "camera 1 OpenCV calibration YAML; empty: pinhole below");
    v("camera2_file", camera2_file, "camera 2 OpenCV calibration YAML; empty: pinhole below");
    v("focal_length_px", focal_length_px, "pinhole fx = fy of a camera without a file").Positive();
    v("width_px", width_px, "image width of a camera without a file (principal point centred)")
        .Positive();
    v("height_px", height_px, "image height of a camera without a file").Positive();
    v("camera1_xyz_m", camera1_xyz_m, "X_WC1 translation, \"x y z\"");
    v("camera1_quat_wxyz", camera1_quat_wxyz, "X_WC1 rotation, unit quaternion \"w x y z\"");
    v("camera2_xyz_m", camera2_xyz_m, "X_WC2 translation, \"x y z\"");
    v("camera2_quat_wxyz", camera2_quat_wxyz, "X_WC2 rotation, unit quaternion \"w x y z\"");
    law.Visit(v);
    v("converge_speed_m_s", converge_speed_m_s,
      "converged when every axis of v stays below this (the paper's 0.5 mm/s)")
        .Positive();
    v("converge_hold_s", converge_hold_s, "... for this long").NonNegative();
    v("pair_tolerance_s", pair_tolerance_s,
      "messages of the two cameras pair when their origin times differ by at most this")
        .NonNegative()
        .Below(1);
    const auto frame_name = [](const std::string& s) {
      return !s.empty() && s.size() <= FixedString<32>::kCapacity;
    };
    v("body_frame", body_frame, "Twist.body: the frame of the robot point")
        .Satisfies("1 to 31 characters", frame_name);
    v("world_frame", world_frame, "Twist.base and expressed_in: the cameras' world frame W")
        .Satisfies("1 to 31 characters", frame_name);
  }
  /// What the parsers below check (robot_patches, target<i>_px, camera<i>_xyz_m and
  /// camera<i>_quat_wxyz), and target_patch not one of robot_patches.
  void Check(ParamCheck& c) const;
};

/// Parsed, checked form of the per-camera parameters. @throws ConfigError.
std::vector<std::string> ParsePatchNames(const std::string& text, const std::string& field);
Eigen::Isometry3d ParseCameraPose(const std::string& xyz, const std::string& quat_wxyz,
                                  const std::string& xyz_field, const std::string& quat_field);

class ImageServo final : public StageOf<ImageServo> {
 public:
  using Params = ImageServoParams;
  static constexpr std::string_view kKind = "ImageServo";
  static constexpr std::string_view kDoc =
      "point-to-point stereo visual servo on tracked patches: e = [r1-t1; r2-t2], "
      "v = -lambda J+ e (damped), twist, error norm and a converged event";

  explicit ImageServo(const Params& p);
  /// Reads the camera files. @throws ConfigError naming the file.
  void Start() override;
  void Process() override;

  /// Messages dropped because the other camera had none close enough in time.
  std::uint64_t unpaired_frames() const { return unpaired_frames_; }
  /// Pairs that gave no command (a patch missing or unconverged, no depth).
  std::uint64_t invalid_pairs() const { return invalid_pairs_; }
  const ImageServoLaw& law() const { return law_; }

  InputPort<TrackedPatches> patches1{*this, "patches1"};
  InputPort<TrackedPatches> patches2{*this, "patches2"};
  /// Optional: the grasp supervisor's state. Connected, the twist is zero outside its
  /// approach phase (the grasping paper's switch to touch); the status still reports.
  InputPort<FusionState> state{*this, "state", InputMode::kLatest, true};
  OutputPort<Twist> twist{*this, "twist"};
  OutputPort<ServoStatus> status{*this, "status"};
  OutputPort<ServoEvent> events{*this, "events"};

 private:
  static constexpr int kFifo = 8;
  struct Fifo {
    std::array<Message<TrackedPatches>, kFifo> items;
    int head = 0;
    int size = 0;
    Message<TrackedPatches>& front() { return items[static_cast<std::size_t>(head)]; }
    void Pop() {
      head = (head + 1) % kFifo;
      --size;
    }
  };

  /// Moves every waiting message of `in` into `fifo` (dropping the oldest when full).
  void Take(InputPort<TrackedPatches>& in, Fifo& fifo);
  /// r_i and t_i of camera i (ideal pixels); false when a patch is unusable.
  bool Measure(int i, const TrackedPatches& patches, StereoPoints& points);
  /// The pixel of patch `name` (image pixels); false when missing, unconverged, not finite.
  bool FindCenter(const TrackedPatches& patches, std::string_view name, Eigen::Vector2d& px);
  void Servo(const Message<TrackedPatches>& m1, const Message<TrackedPatches>& m2);

  Params p_;
  std::vector<std::string> robot_names_;
  std::array<Eigen::Vector2d, 2> fixed_target_px_;
  std::array<CameraModel, 2> models_;
  ImageServoLaw law_;
  ConvergenceMonitor monitor_;
  std::array<Fifo, 2> fifos_;
  Message<TrackedPatches> scratch_;
  Twist twist_;
  std::uint64_t unpaired_frames_ = 0;
  std::uint64_t invalid_pairs_ = 0;
};

}  // namespace vtp
