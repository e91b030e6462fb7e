#pragma once
/// @file
/// TactileServo: the tactile servo of the visuo-tactile framework paper. Each ContactSet
/// gives one sensor twist V_WS_S = P_tact·J_s⁻¹·PID(f − f*), computed by TactileServoLaw
/// (tactile_servo_law.h: feature error, PID, the fixed inverted sensor Jacobian, its signs
/// and the sensor frame convention, z the outward normal). dt comes from the messages'
/// origin times; a message not newer than the previous one is counted as bad input and
/// gives no output.
///
/// Ports: in `contacts` (ContactSet, queue); out `twist` (Twist: body = sensor_frame,
/// base = base_frame, expressed_in = sensor_frame) and `status` (TactileServoStatus).
///
///   tactile_servo:
///     kind: TactileServo
///     params: {set_force_n: 1.0, kp: [1, 1, 0.005, 1], ki: [0.5, 0.5, 0, 0.5],
///              projector_diagonal: [0, 0, 1, 1, 1, 0], sensor_frame: left_sensor}

#include <string>
#include <string_view>
#include <vector>

#include "pipeline/stage.h"
#include "stages/fusion/fusion_params.h"
#include "stages/fusion/fusion_payloads.h"
#include "stages/fusion/fusion_types.h"
#include "stages/fusion/tactile_servo_law.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

struct TactileServoParams {
  double set_x_m = 0;
  double set_y_m = 0;
  double set_force_n = 1.0;
  double set_orientation_rad = 0;
  std::vector<double> kp = {1, 1, 0.005, 1};
  std::vector<double> ki = {0.5, 0.5, 0, 0.5};
  std::vector<double> kd = {0, 0, 0, 0};
  std::vector<double> integral_limit = {0.01, 0.01, 0.005, 0.2};
  std::vector<double> output_limit = {0.02, 0.02, 0.01, 0.5};
  double derivative_filter_s = 0.004;
  double max_dt_s = 0.1;
  std::vector<double> jacobian_scale = {1, 1, 1, 50, 50, 1};
  std::vector<double> projector_diagonal = {1, 1, 1, 1, 1, 1};
  double min_force_n = 0.05;
  double min_eccentricity = 0.2;
  double max_linear_m_s = 0.05;
  double max_angular_rad_s = 0.5;
  double approach_speed_m_s = 0;
  bool pivot_at_contact = false;
  std::string sensor_frame = "sensor";
  std::string base_frame = "world";

  template <class V>
  void Visit(V& v) {
    v("set_x_m", set_x_m, "contact centroid set point x* on the sensor").Finite();
    v("set_y_m", set_y_m, "contact centroid set point y* on the sensor").Finite();
    v("set_force_n", set_force_n, "normal force set point F*").NonNegative();
    v("set_orientation_rad", set_orientation_rad, "contact axis set point alpha* from +x").Finite();
    v("kp", kp, "proportional gains [x, y, force, orientation]: 1/s, 1/s, m/(N s), 1/s")
        .Satisfies(NonNegativeListRule(4), IsNonNegativeList(4));
    v("ki", ki, "integral gains [x, y, force, orientation] (per s of the kp units)")
        .Satisfies(NonNegativeListRule(4), IsNonNegativeList(4));
    v("kd", kd, "derivative gains on the measurement [x, y, force, orientation]")
        .Satisfies(NonNegativeListRule(4), IsNonNegativeList(4));
    v("integral_limit", integral_limit,
      "anti-windup clamp of each channel's integral term, in output units")
        .Satisfies(NonNegativeListRule(4), IsNonNegativeList(4));
    v("output_limit", output_limit, "clamp of each channel's PID output")
        .Satisfies(NonNegativeListRule(4), IsNonNegativeList(4));
    v("derivative_filter_s", derivative_filter_s, "time constant of the derivative's low-pass")
        .NonNegative();
    v("max_dt_s", max_dt_s, "a longer gap between contact messages restarts the PID").Positive();
    v("jacobian_scale", jacobian_scale,
      "row scales s0..s5 of J_s^-1 (vx<-dx, vy<-dy, vz<-dF, wx<-dy, wy<--dx, wz<-da); "
      "s3, s4 in rad/m = 1/rolling radius")
        .Satisfies(FiniteListRule(6), IsFiniteList(6));
    v("projector_diagonal", projector_diagonal, "P_tact diagonal (vx vy vz wx wy wz), 0 or 1")
        .Satisfies(kProjectorRule, ProjectorList);
    v("min_force_n", min_force_n, "a contact counts when its force is at least this").Positive();
    v("min_eccentricity", min_eccentricity,
      "rounder blobs have no axis: their orientation error is 0")
        .InRange(0, 1);
    v("max_linear_m_s", max_linear_m_s, "|v| limit of the twist (direction kept)").Positive();
    v("max_angular_rad_s", max_angular_rad_s, "|w| limit of the twist (direction kept)").Positive();
    v("approach_speed_m_s", approach_speed_m_s,
      "without contact, move toward the touched side (+z) at this speed; 0: stand still")
        .NonNegative();
    v("pivot_at_contact", pivot_at_contact,
      "rotate about the contact centroid, not the sensor origin (v -= w x p_c)");
    v("sensor_frame", sensor_frame, "Twist.body and expressed_in: the sensor frame S")
        .Satisfies(kFrameNameRule, FrameName);
    v("base_frame", base_frame, "Twist.base: the frame the sensor moves in")
        .Satisfies(kFrameNameRule, FrameName);
  }
  /// The law's parameters (call after ValidateParams).
  TactileServoLawParams ToLaw() const;
};

class TactileServo final : public StageOf<TactileServo> {
 public:
  using Params = TactileServoParams;
  static constexpr std::string_view kKind = "TactileServo";
  static constexpr std::string_view kDoc =
      "tactile servo: feature error [dx, dy, dF, dalpha] -> PID -> J_s^-1 -> P_tact, "
      "a sensor-frame twist";

  explicit TactileServo(const Params& p);
  void Process() override;

  const TactileServoLaw& law() const { return law_; }

  InputPort<ContactSet> contacts{*this, "contacts"};
  OutputPort<Twist> twist{*this, "twist"};
  OutputPort<TactileServoStatus> status{*this, "status"};

 private:
  Params p_;
  TactileServoLaw law_;
  Twist twist_;
};

}  // namespace vtp
