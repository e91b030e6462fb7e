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

class TactileSimModel {
 public:
  /// Validates `p` (throws ConfigError) and draws the sensor's calibration from its seed.
  explicit TactileSimModel(const TactileSimParams& p);

  /// Fills `frame` (raw counts) and `truth` for time `t_s` since the start.
  void Render(double t_s, TactileFrame& frame, ContactTruth& truth);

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

  TactileSimParams p_;
  TactileLayout layout_ = TactileLayout::kFlat;
  double radius_m_ = 0;
  TaxelGeometry geometry_;
  std::array<IndenterShape, ContactTruth::kMaxContacts> shapes_{};
  TactileMotion motion_;
  TactileSimCalibration calibration_;
  Random noise_;
  std::array<double, kMaxTaxels> force_n_{};
  std::array<double, kMaxTaxels> pressure_pa_{};
  std::array<double, kMaxTaxels> coupled_pa_{};
};

}  // namespace vtp
