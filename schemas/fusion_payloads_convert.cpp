#include "schemas/fusion_payloads_convert.h"

#include "schemas/convert_checks.h"
#include "schemas/vision_convert.h"

namespace vtp {

using convert::CheckFinite;
using convert::CheckName;
using convert::Reject;

namespace {

constexpr std::size_t kNameCapacity = FixedString<32>::kCapacity;

}  // namespace

void ToProto(const SensorPose& in, v1::SensorPose* out) {
  out->set_sensor_id(in.sensor_id);
  out->set_frame(in.frame.c_str(), in.frame.size());
  out->set_base(in.base.c_str(), in.base.size());
  out->set_valid(in.valid);
  ToProto(in.X_WS, out->mutable_x_ws());
}

bool FromProto(const v1::SensorPose& in, SensorPose* out, std::string* why) {
  Pose3 X_WS;
  if (!CheckName(in.frame(), kNameCapacity, "SensorPose.frame", why) ||
      !CheckName(in.base(), kNameCapacity, "SensorPose.base", why) ||
      !FromProto(in.x_ws(), &X_WS, why, "SensorPose.x_ws")) {
    return false;
  }
  out->sensor_id = in.sensor_id();
  out->frame.assign(in.frame());
  out->base.assign(in.base());
  out->valid = in.valid();
  out->X_WS = X_WS;
  return true;
}

void ToProto(const FramePose& in, v1::FramePose* out) {
  out->set_base(in.base.c_str(), in.base.size());
  out->set_body(in.body.c_str(), in.body.size());
  ToProto(Pose3{in.rotation, in.translation_m}, out->mutable_x_ab());
}

bool FromProto(const v1::FramePose& in, FramePose* out, std::string* why) {
  Pose3 X_AB;
  if (!CheckName(in.base(), kNameCapacity, "FramePose.base", why) ||
      !CheckName(in.body(), kNameCapacity, "FramePose.body", why) ||
      !FromProto(in.x_ab(), &X_AB, why, "FramePose.x_ab")) {
    return false;
  }
  out->base.assign(in.base());
  out->body.assign(in.body());
  out->rotation = X_AB.rotation;
  out->translation_m = X_AB.translation_m;
  return true;
}

void ToProto(const TactileServoStatus& in, v1::TactileServoStatus* out) {
  out->set_in_contact(in.in_contact);
  out->set_pid_reset(in.pid_reset);
  out->set_saturated(in.saturated);
  out->set_contact_id(in.contact_id);
  out->set_error_x_m(in.error[0]);
  out->set_error_y_m(in.error[1]);
  out->set_error_force_n(in.error[2]);
  out->set_error_angle_rad(in.error[3]);
  out->set_command_x_m_s(in.command[0]);
  out->set_command_y_m_s(in.command[1]);
  out->set_command_force_m_s(in.command[2]);
  out->set_command_angle_rad_s(in.command[3]);
  out->set_error_norm(in.error_norm);
}

bool FromProto(const v1::TactileServoStatus& in, TactileServoStatus* out, std::string* why) {
  const Eigen::Vector4d error(in.error_x_m(), in.error_y_m(), in.error_force_n(),
                              in.error_angle_rad());
  const Eigen::Vector4d command(in.command_x_m_s(), in.command_y_m_s(), in.command_force_m_s(),
                                in.command_angle_rad_s());
  if (!error.allFinite()) return Reject(why, "TactileServoStatus.error", "not finite");
  if (!command.allFinite()) return Reject(why, "TactileServoStatus.command", "not finite");
  if (!CheckFinite(in.error_norm(), "TactileServoStatus.error_norm", why)) return false;
  if (in.contact_id() < -1) {
    return Reject(why, "TactileServoStatus.contact_id",
                  std::to_string(in.contact_id()) + ", must be -1 (none) or an id >= 0");
  }
  out->in_contact = in.in_contact();
  out->pid_reset = in.pid_reset();
  out->saturated = in.saturated();
  out->contact_id = in.contact_id();
  out->error = error;
  out->command = command;
  out->error_norm = in.error_norm();
  return true;
}

}  // namespace vtp
