#pragma once
/// @file
/// TactileSim's scripted motions: where the primary indenter is, how hard it presses,
/// how it is turned and whether it slips, as closed-form functions of time.
///
///   press_hold_release  force: ramp up, hold, ramp down, rest (quarters of
///                       press_period_s), repeating; the centre circles the start point
///                       (path_radius_m, path_period_s). Slips while it moves pressed.
///   slide               force ramps up over ramp_s; from onset_s the centre moves along
///                       direction_rad at speed_m_s for distance_m. Slips while moving.
///   roll                as slide, but rolling: the contact moves without slipping and
///                       carries no tangential load.
///   rotate              force ramps up; from onset_s the orientation turns at
///                       angular_speed_rad_s about the centre (torsional slip).
///   stick_slip          force ramps up; the tangential load builds linearly from 0 at
///                       t = 0 to friction_coefficient × force at onset_s while the centre
///                       stays put; from onset_s it slides as in slide, slipping, until
///                       distance_m is covered, then the tangential load is released.
///   load_steps          force steps of peak_force_n / step_count at onset_s,
///                       onset_s + step_period_s, ... up to peak_force_n, then holds.
///   none                no contact.
///
/// Positions are on the sensor surface (x along columns, arc length on a cylinder; y
/// along rows), metres from the centre of taxel (0, 0).

#include "stages/sim/tactile_sim_params.h"

namespace vtp {

/// The primary contact at one instant.
struct MotionState {
  double x_m = 0;
  double y_m = 0;
  double force_n = 0;  ///< normal force of the whole contact, on the sensor or not
  double orientation_rad = 0;
  double angular_velocity_rad_s = 0;
  double velocity_x_m_s = 0;
  double velocity_y_m_s = 0;
  double shear_x_n = 0;  ///< tangential load the indenter applies
  double shear_y_n = 0;
  bool slipping = false;
};

class TactileMotion {
 public:
  /// `start_x_m`, `start_y_m` is where the primary contact starts (or circles about).
  TactileMotion(const TactileSimParams& p, double start_x_m, double start_y_m);
  MotionState At(double t_s) const;
  MotionKind kind() const { return kind_; }

 private:
  /// Force ramp from 0 at t = 0 to the peak at ramp_s.
  double RampedForceN(double t_s) const;
  /// Moves the state from the start along the direction for the distance covered at t_s.
  void Travel(double t_s, MotionState& s) const;

  TactileSimParams p_;
  MotionKind kind_ = MotionKind::kNone;
  double start_x_m_;
  double start_y_m_;
};

}  // namespace vtp
