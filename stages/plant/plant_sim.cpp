#include "stages/plant/plant_sim.h"

#include <cmath>

#include "pipeline/params.h"
#include "stages/plant/plant_command.h"

namespace vtp {
namespace {

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

TactileSimParams PlantTactileParams(const PlantParams& p, int finger) {
  ValidateParams(p);
  TactileSimParams t;
  t.rows = p.rows;
  t.cols = p.cols;
  t.pitch_m = p.pitch_m;
  t.layout = p.fingertip == "cylinder" ? "cylinder" : "flat";
  t.radius_m = p.fingertip == "cylinder" ? p.fingertip_radius_m : 0;
  t.rate_hz = p.control_rate_hz / p.tactile_every;
  t.seed = p.seed + finger;
  t.sensor_id = finger;
  t.indenter = "line";
  t.motion = "none";
  t.peak_force_n = p.reference_force_n;
  t.line_half_width_m = p.line_half_width_m;
  t.line_length_m = p.rows * p.pitch_m;
  t.ideal = p.ideal;
  return t;
}

PlantSim::PlantSim(const Params& p)
    : model_(p),
      tactile_{TactileSimModel(PlantTactileParams(p, PlantModel::kLeft)),
               TactileSimModel(PlantTactileParams(p, PlantModel::kRight))},
      period_ns_(static_cast<std::int64_t>(std::llround(1e9 / p.control_rate_hz))) {}

void PlantSim::RenderFace(int finger, double t_s) {
  const PlantContactTruth& c = model_.truth().contacts[finger];
  const PrismFaceContact& face = model_.face_contact(finger);
  const TaxelGeometry& grid = tactile_[finger].geometry();
  const auto n = static_cast<std::size_t>(grid.rows * grid.cols);
  std::fill(face_forces_n_.begin(), face_forces_n_.begin() + static_cast<std::ptrdiff_t>(n), 0.0);
  ContactTruth& truth = contact_truth_[finger];
  truth.count = 0;
  if (c.in_contact) {  // PlantModel sets it only on a face contact
    AddLinearTaxelForces(face.region, face.pressure, grid,
                         std::span<double>(face_forces_n_.data(), n));
    ContactTruth::Contact& t = truth.contacts[0];
    t = ContactTruth::Contact{};
    t.x_m = face.centroid_m.x();
    t.y_m = face.centroid_m.y();
    t.force_n = face.force_n;
    t.orientation_rad = face.orientation_rad;
    t.area_m2 = face.area_m2;
    t.slipping = c.slipping;
    const Eigen::Vector2d v = model_.SensorVelocityMS(finger);
    const Eigen::Vector2d shear = model_.SensorShearN(finger);
    t.velocity_x_m_s = v.x();
    t.velocity_y_m_s = v.y();
    t.shear_x_n = shear.x();
    t.shear_y_n = shear.y();
    truth.count = 1;
  }
  tactile_[finger].RenderTaxelForces(t_s, std::span<const double>(face_forces_n_.data(), n),
                                     frames_[finger]);
}

void PlantSim::RenderTactile(int finger, double t_s) {
  if (model_.object() == PlantObjectShape::kPrism) {
    RenderFace(finger, t_s);
    return;
  }
  const PlantContactTruth& c = model_.truth().contacts[finger];
  IndenterContact contact;
  int count = 0;
  if (c.in_contact) {
    contact.shape = IndenterShape::kLine;
    contact.x_m = c.x_m;
    contact.y_m = c.y_m;
    contact.force_n = c.normal_force_n;
    contact.orientation_rad = c.orientation_rad;
    contact.line_length_m = std::max(c.line_length_m, 1e-6);
    const Eigen::Vector2d v = model_.SensorVelocityMS(finger);
    const Eigen::Vector2d shear = model_.SensorShearN(finger);
    contact.velocity_x_m_s = v.x();
    contact.velocity_y_m_s = v.y();
    contact.shear_x_n = shear.x();
    contact.shear_y_n = shear.y();
    contact.slipping = c.slipping;
    count = 1;
  }
  tactile_[finger].RenderContacts(t_s, std::span<const IndenterContact>(&contact, count),
                                  frames_[finger], contact_truth_[finger]);
}

void PlantSim::Process() {
  const std::int64_t now = NowNs();
  if (steps_ >= 0) {
    ToolCommand command;
    if (const Message<Twist>* m = twist.Latest()) {
      const Twist& t = m->payload;
      const bool finite = Finite(t.linear_m_s) && Finite(t.angular_rad_s);
      if (!finite || !AddBodyTwist(model_, t.body.view(), t.linear_m_s, t.angular_rad_s, command)) {
        if (m->seq != last_bad_twist_seq_) CountBadInput();
        last_bad_twist_seq_ = m->seq;
      }
    }
    if (const Message<PlantCommand>* m = gripper.Latest()) {
      if (std::isfinite(m->payload.v_gripper_m_s)) {
        command.opening_rate_m_s += m->payload.v_gripper_m_s;
      } else {
        CountBadInput();
      }
    }
    if (const Message<GripperCommand>* m = grasp.Latest()) {
      const GripperCommand& g = m->payload;
      const bool finite = std::isfinite(g.approach_speed_m_s) && std::isfinite(g.v_tool_m_s) &&
                          std::isfinite(g.v_gripper_m_s) && std::isfinite(g.roll_rad_s);
      if (finite) {
        AddGraspCommand(model_, g, command);
      } else if (m->seq != last_bad_grasp_seq_) {
        CountBadInput();
        last_bad_grasp_seq_ = m->seq;
      }
    }
    model_.Step(command.v_WT_W_m_s, command.w_WT_W_rad_s, command.opening_rate_m_s);
  }
  ++steps_;
  const double t_s = model_.truth().time_s;
  truth_ = model_.truth();
  const bool render = steps_ % model_.params().tactile_every == 0;
  for (int f = 0; f < 2; ++f) {
    if (render) RenderTactile(f, t_s);
    double area_m2 = 0;
    for (int k = 0; k < contact_truth_[f].count; ++k)
      area_m2 += contact_truth_[f].contacts[k].area_m2;
    truth_.contacts[f].area_m2 = truth_.contacts[f].in_contact ? area_m2 : 0;
  }
  if (render) {
    tactile_left.Emit(frames_[PlantModel::kLeft], now);
    tactile_right.Emit(frames_[PlantModel::kRight], now);
    contact_truth_left.Emit(contact_truth_[PlantModel::kLeft], now);
    contact_truth_right.Emit(contact_truth_[PlantModel::kRight], now);
  }
  truth.Emit(truth_, now);
  for (int f = 0; f < 2; ++f) {
    SensorPose pose;
    pose.sensor_id = f == PlantModel::kLeft ? 0 : 1;  // as the tactile frames
    pose.frame.assign(f == PlantModel::kLeft ? "sensor_left" : "sensor_right");
    pose.base.assign("world");
    pose.X_WS = Pose3::FromIsometry(PublishedSensorPose(model_, f));
    (f == PlantModel::kLeft ? sensor_pose_left : sensor_pose_right).Emit(pose, now);
  }
  if (steps_ % model_.params().object_pose_every == 0) {
    object_pose_.object.assign("object");
    object_pose_.valid = true;
    object_pose_.X_CO = truth_.X_WO;  // the "camera" is the world frame
    object_pose_.has_world = true;
    object_pose_.X_WO = truth_.X_WO;
    object_pose.Emit(object_pose_, now);
  }
}

}  // namespace vtp
