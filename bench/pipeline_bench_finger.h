#pragma once
/// @file
/// One finger's chain as plain algorithm calls, for the TBB variant (and the
/// single-thread cost breakdown): the pure classes and functions behind the stages
/// (TaxelCalibrator, ContactFeatureExtractor, TactileServoLaw, MaintainAdjustTwist,
/// FuseTwists), called the way each stage adapter calls them, with the same parameters
/// (parsed from the same YAML), and a DDS writer publishing the twist exactly as
/// DdsPublish does (protobuf vtp.v1.Twist with its Header, Fast DDS, shared memory).

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "bench/pipeline_bench_common.h"
#include "dds/bytes_writer.h"
#include "dds/participant.h"
#include "pipeline/message.h"
#include "stages/fusion/tactile_servo.h"
#include "stages/fusion/twist_fusion_stage.h"
#include "stages/tactile/calibration_core.h"
#include "stages/tactile/contact_features.h"
#include "stages/tactile/taxel_calibration.h"
#include "stages/visual_servo/visual_servo.h"
#include "vtp/fusion.pb.h"

namespace vtp::bench {

/// TaxelCalibration's work: tare, then raw counts → Pa. No output while taring.
class FingerCalibration {
 public:
  FingerCalibration();
  bool Run(const Message<TactileFrame>& in, Message<TactileFrame>& out);

 private:
  TaxelCalibrationParams p_;
  std::unique_ptr<TaxelCalibrator> calibrator_;
  std::int64_t last_origin_ns_ = -1;
};

/// ContactFeatures' work: contacts of a calibrated frame (events computed, not sent).
class FingerFeatures {
 public:
  FingerFeatures();
  bool Run(const Message<TactileFrame>& in, Message<ContactSet>& out);

 private:
  ContactFeatureExtractor extractor_;
  ContactEventBuffer events_;
};

/// TactileServo's work: the sensor-frame tactile twist.
class FingerTactileServo {
 public:
  explicit FingerTactileServo(int finger);
  bool Run(const Message<ContactSet>& in, Message<Twist>& out);

 private:
  TactileServoLaw law_;
  Twist twist_;
};

/// VisualServo's work (maintain_adjust): the world-frame visual twist from the contact
/// centroid, the object pose and the sensor pose (zero without a valid pose or contact).
class FingerVisualServo {
 public:
  explicit FingerVisualServo(int finger);
  void Run(const Message<ContactSet>& in, const std::optional<MarkerPose>& object,
           const std::optional<SensorPose>& sensor, Message<Twist>& out);

 private:
  VisualServoParams p_;
  Eigen::Vector3d contact_target_O_;
  Twist twist_;
};

/// TwistFusion's work: P_tact·V_tact + (I − P_tact)·P_vis·V_vis in S, then to the world.
class FingerFusion {
 public:
  explicit FingerFusion(int finger);
  void Run(const Message<Twist>& tactile, const Message<Twist>& visual, Message<Twist>& out);

 private:
  TwistFusionParams p_;
  FusionPriority priority_;
  Vector6d p_tact_;
  Vector6d p_vis_;
  Eigen::Isometry3d X_WS_;
  Twist twist_;
};

/// The DDS participant DdsPublish uses for the bench's topics (domain, shared memory),
/// from the process's participant cache; main keeps one alive so that no run pays for
/// making it.
std::shared_ptr<dds::Participant> BenchParticipant(int dds_domain);

/// DdsPublish's work for a Twist: header, protobuf serialization, DataWriter::write.
class TwistWriter {
 public:
  TwistWriter(int finger, int dds_domain);
  ~TwistWriter();
  /// False when Fast DDS refused the sample.
  bool Publish(const Message<Twist>& m);

 private:
  std::string source_;
  std::shared_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::BytesWriter> writer_;
  v1::Twist proto_;
  std::string bytes_;
};

}  // namespace vtp::bench
