// The registered wire types: one per in-process payload that has a vtp.v1 message.
// Adding a type: write its ToProto/FromProto in schemas/, then add one line below.
// ContactSet and Twist also have hand-written codecs of the same bytes (*_wire.h).

#include "schemas/camera_truth_convert.h"
#include "schemas/fusion_convert.h"
#include "schemas/fusion_payloads_convert.h"
#include "schemas/grasp_convert.h"
#include "schemas/optical_convert.h"
#include "schemas/plant_convert.h"
#include "schemas/servo_convert.h"
#include "schemas/tactile_convert.h"
#include "schemas/vision_convert.h"
#include "wire/contact_set_wire.h"
#include "wire/proto_wire_type.h"
#include "wire/twist_wire.h"

namespace vtp::io {

const std::vector<const WireType*>& AllWireTypes() {
  static const ProtoWireType<TactileFrame, v1::TactileFrame> tactile_frame;
  static const ProtoWireType<ContactSet, v1::ContactSet, ContactSetWire> contact_set;
  static const ProtoWireType<ContactTruth, v1::ContactTruth> contact_truth;
  static const ProtoWireType<TactileEvent, v1::TactileEvent> tactile_event;
  static const ProtoWireType<MarkerPose, v1::MarkerPose> marker_pose;
  static const ProtoWireType<TrackedPatches, v1::TrackedPatches> tracked_patches;
  static const ProtoWireType<Twist, v1::Twist, TwistWire> twist;
  static const ProtoWireType<FusionState, v1::FusionState> fusion_state;
  static const ProtoWireType<PointCloud, v1::PointCloud> point_cloud;
  static const ProtoWireType<GripperCommand, v1::GripperCommand> gripper_command;
  static const ProtoWireType<PhaseEvent, v1::PhaseEvent> phase_event;
  static const ProtoWireType<SensorPose, v1::SensorPose> sensor_pose;
  static const ProtoWireType<FramePose, v1::FramePose> frame_pose;
  static const ProtoWireType<TactileServoStatus, v1::TactileServoStatus> tactile_servo_status;
  static const ProtoWireType<ServoStatus, v1::ServoStatus> servo_status;
  static const ProtoWireType<ServoEvent, v1::ServoEvent> servo_event;
  static const ProtoWireType<PlantCommand, v1::PlantCommand> plant_command;
  static const ProtoWireType<PlantTruth, v1::PlantTruth> plant_truth;
  static const ProtoWireType<CameraTruth, v1::CameraTruth> camera_truth;
  static const ProtoWireType<OpticalForces, v1::OpticalForces> optical_forces;
  static const ProtoWireType<OpticalTruth, v1::OpticalTruth> optical_truth;
  static const std::vector<const WireType*> all = {
      &tactile_frame,   &contact_set,   &contact_truth, &tactile_event,        &marker_pose,
      &tracked_patches, &twist,         &fusion_state,  &point_cloud,          &gripper_command,
      &phase_event,     &sensor_pose,   &frame_pose,    &tactile_servo_status, &servo_status,
      &servo_event,     &plant_command, &plant_truth,   &camera_truth,         &optical_forces,
      &optical_truth};
  return all;
}

}  // namespace vtp::io
