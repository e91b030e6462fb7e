#pragma once
/// @file
/// TactileSimModel: the pure simulator behind the TactileSim stage. No ports, no
/// threads: Render(t) gives the raw frame and the exact contact truth at time t.
///
/// Per frame: the motion script (tactile_motion.h) places up to four indenters; each
/// one's pressure (tactile_contact_model.h) is integrated over every taxel's square and,
/// exactly, over the sensor's area for the truth; the per-taxel pressure then goes
/// through crosstalk, nonlinearity, gain, offset, drift, noise, the ADC and faults
/// (tactile_nonidealities.h). Everything is sized at construction; Render allocates
/// nothing.
///
/// The true calibration is TrueCalibration(); the noiseless per-taxel force of the last
/// frame, before crosstalk and the ADC, is TaxelForces().

#include <array>
#include <span>

#include "stages/sim/random.h"
#include "stages/sim/tactile_contact_model.h"
#include "stages/sim/tactile_motion.h"
#include "stages/sim/tactile_nonidealities.h"
#include "stages/sim/tactile_sim_params.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

/// One contact given by the caller rather than by the motion script (RenderContacts):
/// a closed-loop plant places its contacts from its own geometry. Positions are on the
/// sensor surface (x along columns, arc length on a cylinder; y along rows), metres from
/// the centre of taxel (0, 0).
struct IndenterContact {
  IndenterShape shape = IndenterShape::kLine;
  double x_m = 0;
  double y_m = 0;
  double force_n = 0;          ///< normal force of the whole contact
  double orientation_rad = 0;  ///< line: axis from +x
  double line_length_m = 0;    ///< line: contact length; 0 takes the parameter line_length_m
  double velocity_x_m_s = 0;
  double velocity_y_m_s = 0;
  double shear_x_n = 0;  ///< tangential load the contact applies
  double shear_y_n = 0;
  bool slipping = false;
};

class TactileSimModel {
 public:
  /// Validates `p` (ValidateParams: throws ConfigError) and draws the sensor's calibration from its
  /// seed.
  explicit TactileSimModel(const TactileSimParams& p);

  /// Fills `frame` (raw counts) and `truth` for time `t_s` since the start.
  void Render(double t_s, TactileFrame& frame, ContactTruth& truth);

  /// Fills `frame` and `truth` at time `t_s` from the given contacts instead of the
  /// scripted motion (at most ContactTruth::kMaxContacts are used; the rest are
  /// ignored). Contact size follows the same Hertz laws as Render; the non-idealities
  /// are the same. Allocates nothing.
  void RenderContacts(double t_s, std::span<const IndenterContact> contacts, TactileFrame& frame,
                      ContactTruth& truth);

  /// Fills `frame` at time `t_s` from noiseless taxel forces the caller integrated itself
  /// (N, row-major rows × cols; e.g. a face contact's pressure field), with the same
  /// non-idealities as Render. The caller fills the truth. Allocates nothing.
  void RenderTaxelForces(double t_s, std::span<const double> taxel_force_n, TactileFrame& frame);

  /// The calibration the frames are made with (see tactile_nonidealities.h).
  const TactileSimCalibration& TrueCalibration() const { return calibration_; }
  /// Noiseless force on each taxel (N, row-major) in the last Render: the pressure
  /// integrated over its square, before crosstalk and the ADC. Accurate to 0.05 % of the
  /// contact's force in taxels its rim crosses at subsamples 8 (0.01 % at 16), better
  /// elsewhere; a punch's is exact.
  std::span<const double> TaxelForces() const {
    return {force_n_.data(), static_cast<std::size_t>(geometry_.rows * geometry_.cols)};
  }
  /// The primary indenter's scripted state at `t_s`.
  MotionState MotionAt(double t_s) const { return motion_.At(t_s); }

  const TaxelGeometry& geometry() const { return geometry_; }
  /// The cylinder's radius (after radius_m = 0 is resolved), or 0 when flat.
  double radius_m() const { return radius_m_; }
  /// The parameters in effect (with `ideal`, the non-idealities are zero here).
  const TactileSimParams& params() const { return p_; }

 private:
  PressurePatch PatchFor(IndenterShape shape, double force_n, double orientation_rad) const;
  /// Turns force_n_ into the raw frame (shared by Render and RenderContacts).
  void FinishFrame(double t_s, TactileFrame& frame);

  TactileSimParams p_;
  TactileLayout layout_ = TactileLayout::kFlat;
  double radius_m_ = 0;
  TaxelGeometry geometry_;
  std::array<IndenterShape, ContactTruth::kMaxContacts> shapes_{};
  TactileMotion motion_;
  TactileSimCalibration calibration_;
  Random noise_;
  TactileMismatchState mismatch_state_;
  std::array<double, kMaxTaxels> force_n_{};
  std::array<double, kMaxTaxels> pressure_pa_{};
  std::array<double, kMaxTaxels> coupled_pa_{};
};

}  // namespace vtp
