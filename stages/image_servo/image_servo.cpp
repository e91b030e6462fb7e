#include "stages/image_servo/image_servo.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "pipeline/config_error.h"
#include "pipeline/number_list.h"

namespace vtp {

namespace {

Eigen::Vector2d ParsePixel(const std::string& text, const std::string& field) {
  const std::vector<double> v = ParseNumberList(text, field, 2);
  return {v[0], v[1]};
}

ServoCamera ToServoCamera(const CameraModel& m, const Eigen::Isometry3d& X_WC) {
  ServoCamera c;
  c.fx_px = m.fx;
  c.fy_px = m.fy;
  c.cx_px = m.cx;
  c.cy_px = m.cy;
  c.X_WC = X_WC;
  return c;
}

}  // namespace

std::vector<std::string> ParsePatchNames(const std::string& text, const std::string& field) {
  std::string spaced = text;
  std::replace(spaced.begin(), spaced.end(), ',', ' ');
  std::istringstream in(spaced);
  std::vector<std::string> names;
  std::string name;
  while (in >> name) {
    Require(name.size() <= FixedString<32>::kCapacity, field, '"' + text + '"',
            "patch name '" + name + "' is longer than 31 characters");
    names.push_back(name);
  }
  Require(!names.empty() && names.size() <= static_cast<std::size_t>(TrackedPatches::kMaxPatches),
          field, '"' + text + '"', "must name 1 to 8 patches");
  return names;
}

Eigen::Isometry3d ParseCameraPose(const std::string& xyz, const std::string& quat_wxyz,
                                  const std::string& xyz_field, const std::string& quat_field) {
  const std::vector<double> t = ParseNumberList(xyz, xyz_field, 3);
  const std::vector<double> q = ParseNumberList(quat_wxyz, quat_field, 4);
  const Eigen::Quaterniond rotation(q[0], q[1], q[2], q[3]);
  Require(std::abs(rotation.norm() - 1.0) < 1e-3, quat_field, '"' + quat_wxyz + '"',
          "must be a unit quaternion (norm within 1e-3 of 1)");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = rotation.normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
  return X;
}

void ImageServoParams::Check(ParamCheck& c) const {
  std::vector<std::string> robot;
  if (c.Parses([&] { robot = ParsePatchNames(robot_patches, "robot_patches"); })) {
    c.Require(
        target_patch.empty() || std::find(robot.begin(), robot.end(), target_patch) == robot.end(),
        "target_patch", target_patch, "must not be one of robot_patches");
  }
  c.Parses([&] { ParsePixel(target1_px, "target1_px"); });
  c.Parses([&] { ParsePixel(target2_px, "target2_px"); });
  c.Parses([&] {
    ParseCameraPose(camera1_xyz_m, camera1_quat_wxyz, "camera1_xyz_m", "camera1_quat_wxyz");
  });
  c.Parses([&] {
    ParseCameraPose(camera2_xyz_m, camera2_quat_wxyz, "camera2_xyz_m", "camera2_quat_wxyz");
  });
}

ImageServo::ImageServo(const Params& p)
    : p_((ValidateParams(p), p)),
      robot_names_(ParsePatchNames(p.robot_patches, "robot_patches")),
      fixed_target_px_{ParsePixel(p.target1_px, "target1_px"),
                       ParsePixel(p.target2_px, "target2_px")},
      law_(p.law, {}),
      monitor_(p.converge_speed_m_s, p.converge_hold_s) {
  twist_.body.assign(p_.body_frame);
  twist_.base.assign(p_.world_frame);
  twist_.expressed_in.assign(p_.world_frame);
}

void ImageServo::Start() {
  const std::array<std::string, 2> files = {p_.camera1_file, p_.camera2_file};
  std::array<ServoCamera, 2> cameras;
  for (int i = 0; i < 2; ++i) {
    const std::string n = std::to_string(i + 1);
    CameraModel& m = models_[static_cast<std::size_t>(i)];
    if (files[static_cast<std::size_t>(i)].empty()) {
      m = CameraModel::Pinhole(p_.width_px, p_.height_px, p_.focal_length_px, "camera" + n);
    } else {
      try {
        m = LoadCameraModel(files[static_cast<std::size_t>(i)]);
      } catch (const ConfigError& e) {
        throw ConfigError("camera" + n + "_file", "camera" + n + "_file: " + e.what());
      }
    }
    Require(m.valid(), "camera" + n + "_file", files[static_cast<std::size_t>(i)],
            "focal lengths must be finite and > 0");
    const Eigen::Isometry3d X_WC = i == 0 ? ParseCameraPose(p_.camera1_xyz_m, p_.camera1_quat_wxyz,
                                                            "camera1_xyz_m", "camera1_quat_wxyz")
                                          : ParseCameraPose(p_.camera2_xyz_m, p_.camera2_quat_wxyz,
                                                            "camera2_xyz_m", "camera2_quat_wxyz");
    cameras[static_cast<std::size_t>(i)] = ToServoCamera(m, X_WC);
  }
  law_ = ImageServoLaw(p_.law, cameras);
  monitor_.Reset();
}

void ImageServo::Take(InputPort<TrackedPatches>& in, Fifo& fifo) {
  while (in.Read(scratch_)) {
    if (fifo.size == kFifo) {  // the other camera is far behind: keep the newest
      fifo.Pop();
      ++unpaired_frames_;
    }
    fifo.items[static_cast<std::size_t>((fifo.head + fifo.size) % kFifo)] = scratch_;
    ++fifo.size;
  }
}

bool ImageServo::FindCenter(const TrackedPatches& patches, std::string_view name,
                            Eigen::Vector2d& px) {
  const int n = std::clamp(patches.count, 0, TrackedPatches::kMaxPatches);
  for (int k = 0; k < n; ++k) {
    const TrackedPatches::Patch& patch = patches.patches[static_cast<std::size_t>(k)];
    if (patch.name.view() != name) continue;
    if (!patch.center_px.allFinite()) {
      CountBadInput();
      return false;
    }
    if (p_.require_converged && !patch.converged) return false;
    px = patch.center_px;
    return true;
  }
  return false;
}

bool ImageServo::Measure(int i, const TrackedPatches& patches, StereoPoints& points) {
  const CameraModel& m = models_[static_cast<std::size_t>(i)];
  // Tracked centres are image pixels; the law wants ideal pinhole pixels.
  auto ideal = [&m](const Eigen::Vector2d& uv) {
    if (!m.has_distortion()) return uv;
    const Eigen::Vector2d xy = m.PixelToNormalized(uv);
    return Eigen::Vector2d(m.fx * xy.x() + m.cx, m.fy * xy.y() + m.cy);
  };
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (const std::string& name : robot_names_) {
    Eigen::Vector2d px;
    if (!FindCenter(patches, name, px)) return false;
    sum += ideal(px);
  }
  points.robot_px[static_cast<std::size_t>(i)] = sum / static_cast<double>(robot_names_.size());
  Eigen::Vector2d target = fixed_target_px_[static_cast<std::size_t>(i)];
  if (!p_.target_patch.empty() && !FindCenter(patches, p_.target_patch, target)) return false;
  points.target_px[static_cast<std::size_t>(i)] = ideal(target);
  return true;
}

void ImageServo::Servo(const Message<TrackedPatches>& m1, const Message<TrackedPatches>& m2) {
  const std::int64_t origin_ns = std::min(m1.origin_ns, m2.origin_ns);
  StereoPoints points;
  ImageServoCommand cmd;
  if (Measure(0, m1.payload, points) && Measure(1, m2.payload, points)) {
    cmd = law_.Compute(points);
  } else {
    cmd.valid = false;
  }
  if (!cmd.valid) {
    ++invalid_pairs_;
    cmd.v_W_m_s.setZero();
  }

  const ConvergenceMonitor::Transition transition =
      monitor_.Update(cmd.v_W_m_s, cmd.valid, std::max(m1.origin_ns, m2.origin_ns));

  const Message<FusionState>* phase = state.Latest();
  const bool touch_drives = phase != nullptr && phase->payload.phase != FusionPhase::kApproach;
  twist_.linear_m_s = touch_drives ? Eigen::Vector3d::Zero() : cmd.v_W_m_s;
  twist_.angular_rad_s.setZero();
  twist.Emit(twist_, origin_ns);

  ServoStatus s;
  s.valid = cmd.valid;
  s.converged = monitor_.converged();
  s.error_px = {cmd.e_px.head<2>(), cmd.e_px.tail<2>()};
  s.error_norm_px = cmd.error_norm_px;
  s.speed_m_s = cmd.v_W_m_s.norm();
  s.robot_W_m = cmd.p_W_m;
  s.depth_m = cmd.depth_m;
  s.triangulated = cmd.triangulated;
  s.sigma_min = cmd.sigma_min;
  s.sigma_max = cmd.sigma_max;
  s.damping = cmd.damping;
  s.speed_limited = cmd.speed_limited;
  status.Emit(s, origin_ns);

  if (transition != ConvergenceMonitor::Transition::kNone) {
    ServoEvent e;
    e.kind = transition == ConvergenceMonitor::Transition::kConverged ? ServoEvent::Kind::kConverged
                                                                      : ServoEvent::Kind::kResumed;
    e.error_norm_px = cmd.error_norm_px;
    e.speed_m_s = s.speed_m_s;
    events.Emit(e, origin_ns);
  }
}

void ImageServo::Process() {
  Take(patches1, fifos_[0]);
  Take(patches2, fifos_[1]);
  const auto tolerance_ns = static_cast<std::int64_t>(p_.pair_tolerance_s * 1e9);
  Fifo& a = fifos_[0];
  Fifo& b = fifos_[1];
  while (a.size > 0 && b.size > 0) {
    const std::int64_t d = a.front().origin_ns - b.front().origin_ns;
    if (std::abs(d) <= tolerance_ns) {
      Servo(a.front(), b.front());
      a.Pop();
      b.Pop();
    } else {
      (d < 0 ? a : b).Pop();  // the older one has no partner: the other camera moved on
      ++unpaired_frames_;
    }
  }
}

}  // namespace vtp
