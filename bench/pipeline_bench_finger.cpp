#include "bench/pipeline_bench_finger.h"

#include <span>

#include "dds/participant_cache.h"
#include "pipeline/check.h"
#include "schemas/fusion_convert.h"
#include "stages/dds/dds_endpoint.h"
#include "stages/fusion/fusion_params.h"
#include "stages/fusion/twist_fusion.h"
#include "stages/visual_servo/visual_params.h"
#include "stages/visual_servo/visual_servo_law.h"

namespace vtp::bench {

// ---- calibration (TaxelCalibration::Build and ::Process) ----------------------------

FingerCalibration::FingerCalibration()
    : p_(ParseParams<TaxelCalibrationParams>(CalibrationParamsYaml(), "calibration")) {}

bool FingerCalibration::Run(const Message<TactileFrame>& in, Message<TactileFrame>& out) {
  const TactileFrame& f = in.payload;
  if (!calibrator_) {  // no calibration file: the first frame gives the dimensions
    CalibrationData data = IdentityCalibration(f.rows, f.cols, f.sensor_id);
    data.gain_pa_per_count.assign(static_cast<std::size_t>(f.size()), p_.gain_pa_per_count);
    data.crosstalk_ratio = p_.crosstalk_ratio;
    calibrator_ = std::make_unique<TaxelCalibrator>(data, p_.Options());
  }
  const double dt_s =
      last_origin_ns_ < 0 ? 0.0 : static_cast<double>(in.origin_ns - last_origin_ns_) * 1e-9;
  last_origin_ns_ = in.origin_ns;
  const auto n = static_cast<std::size_t>(f.size());
  TactileFrame& o = out.payload;
  const CalibrationStatus status = calibrator_->Calibrate(
      std::span<const float>(f.values.data(), n), dt_s, std::span<float>(o.values.data(), n));
  if (status != CalibrationStatus::kCalibrated) return false;
  o.sensor_id = f.sensor_id;
  o.rows = f.rows;
  o.cols = f.cols;
  o.pitch_m = f.pitch_m;
  o.unit = TactileUnit::kPressurePa;
  o.layout = f.layout;
  o.radius_m = f.radius_m;
  out.seq = in.seq;
  out.origin_ns = in.origin_ns;
  return true;
}

// ---- contact features ----------------------------------------------------------------

FingerFeatures::FingerFeatures()
    : extractor_(ParseParams<ContactFeaturesParams>(FeatureParamsYaml(), "features"), kMaxTaxels) {}

bool FingerFeatures::Run(const Message<TactileFrame>& in, Message<ContactSet>& out) {
  const TactileFrame& f = in.payload;
  if (extractor_.Update(TaxelGrid::Of(f), 0.0, out.payload, events_) !=
      ContactFeatureExtractor::Result::kOk) {
    return false;
  }
  out.payload.sensor_id = f.sensor_id;
  out.seq = in.seq;
  out.origin_ns = in.origin_ns;
  return true;
}

// ---- tactile servo -------------------------------------------------------------------

FingerTactileServo::FingerTactileServo(int finger)
    : law_(ParseParams<TactileServoParams>(TactileServoParamsYaml(finger), "tactile servo")
               .ToLaw()) {
  const std::string frame = std::string(FingerName(finger)) + "_sensor";
  twist_.body.assign(frame);
  twist_.base.assign("world");
  twist_.expressed_in.assign(frame);
}

bool FingerTactileServo::Run(const Message<ContactSet>& in, Message<Twist>& out) {
  const TactileServoStep step = law_.Update(in.payload, in.origin_ns);
  if (step.stale) return false;
  twist_.linear_m_s = step.twist.head<3>();
  twist_.angular_rad_s = step.twist.tail<3>();
  out.payload = twist_;
  out.seq = in.seq;
  out.origin_ns = in.origin_ns;
  return true;
}

// ---- visual servo (VisualServo::Tick, mode maintain_adjust) --------------------------

FingerVisualServo::FingerVisualServo(int finger)
    : p_(ParseParams<VisualServoParams>(VisualServoParamsYaml(finger), "visual servo")),
      contact_target_O_(visual::ParseVector3(p_.contact_target_o_m, "contact_target_o_m")) {
  VTP_CHECK(p_.ParsedMode() == VisualServoMode::kMaintainAdjust);
  twist_.body.assign(p_.body_frame);
  twist_.base.assign(p_.world_frame);
  twist_.expressed_in.assign(p_.world_frame);
}

void FingerVisualServo::Run(const Message<ContactSet>& in, const std::optional<MarkerPose>& object,
                            const std::optional<SensorPose>& sensor, Message<Twist>& out) {
  VisualServoCommand c;
  Eigen::Vector3d p_c_S = Eigen::Vector3d::Zero();
  if (object && sensor && object->valid && object->has_world && sensor->valid &&
      visual::ContactCentroid(in.payload, p_c_S) == visual::CentroidResult::kOk) {
    c = MaintainAdjustTwist(object->X_WO.ToIsometry(), sensor->X_WS.ToIsometry(), p_c_S,
                            contact_target_O_, p_.gains);
  }
  twist_.linear_m_s = c.v_W_m_s;
  twist_.angular_rad_s = c.w_W_rad_s;
  out.payload = twist_;
  out.seq = in.seq;
  out.origin_ns = in.origin_ns;
}

// ---- fusion (TwistFusion::Fuse without state or pose inputs) -------------------------

FingerFusion::FingerFusion(int finger)
    : p_(ParseParams<TwistFusionParams>(FusionParamsYaml(finger), "fusion")),
      priority_(ParseFusionPriority(p_.priority, "priority")),
      p_tact_(ToVector<6>(p_.p_tact_diagonal)),
      p_vis_(ToVector<6>(p_.p_vis_diagonal)),
      X_WS_(
          PoseFromLists(p_.sensor_xyz_m, p_.sensor_quat_wxyz, "sensor_xyz_m", "sensor_quat_wxyz")) {
  VTP_CHECK(p_.world_twist == "sensor_origin");
  twist_.body.assign(p_.sensor_frame);
  twist_.base.assign(p_.world_frame);
  twist_.expressed_in.assign(p_.world_frame);
}

void FingerFusion::Run(const Message<Twist>& tactile, const Message<Twist>& visual,
                       Message<Twist>& out) {
  Vector6d v_tact;
  v_tact << tactile.payload.linear_m_s, tactile.payload.angular_rad_s;
  Vector6d v_vis;
  v_vis << visual.payload.linear_m_s, visual.payload.angular_rad_s;
  v_vis = RotateTwist(X_WS_.linear().transpose()) * v_vis;  // expressed in W → in S
  const Vector6d v_s = FuseTwists(p_tact_, v_tact, p_vis_, v_vis, priority_);
  const Vector6d v_w = RotateTwist(X_WS_.linear()) * v_s;
  twist_.linear_m_s = v_w.head<3>();
  twist_.angular_rad_s = v_w.tail<3>();
  out.payload = twist_;
  out.seq = tactile.seq;
  out.origin_ns = tactile.origin_ns;
}

// ---- publish (DdsPublish + ProtoWireType::ReadSerialized) ----------------------------

namespace {
io::DdsEndpoint TwistEndpoint(int finger, int dds_domain) {
  return io::ResolveDdsEndpoint(TwistTopic(finger), "Twist", "sensor", 4, dds_domain, "shm");
}
}  // namespace

std::shared_ptr<dds::Participant> BenchParticipant(int dds_domain) {
  return dds::SharedParticipant(TwistEndpoint(0, dds_domain).participant);
}

TwistWriter::TwistWriter(int finger, int dds_domain)
    : source_(std::string(FingerName(finger)) + "_fusion.twist") {
  const io::DdsEndpoint endpoint = TwistEndpoint(finger, dds_domain);
  participant_ = dds::SharedParticipant(endpoint.participant);
  writer_ = std::make_unique<dds::BytesWriter>(*participant_, TwistTopic(finger),
                                               endpoint.wire->dds_type_name(), endpoint.qos);
}

TwistWriter::~TwistWriter() { writer_.reset(); }

bool TwistWriter::Publish(const Message<Twist>& m) {
  ToProto(m.payload, &proto_);
  v1::Header* header = proto_.mutable_header();
  header->set_seq(m.seq);
  header->set_stamp_ns(m.stamp_ns);
  header->set_origin_ns(m.origin_ns);
  header->set_frame_id("");
  header->set_source(source_);
  VTP_CHECK(proto_.SerializeToString(&bytes_));
  return writer_->Write(std::span<const std::uint8_t>(
      reinterpret_cast<const std::uint8_t*>(bytes_.data()), bytes_.size()));
}

}  // namespace vtp::bench
