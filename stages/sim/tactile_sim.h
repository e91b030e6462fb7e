#pragma once
/// @file
/// TactileSim: a simulated tactile array with exact ground truth, deterministic per seed.
///
/// rows × cols taxels at pitch_m, on a flat surface or round a cylinder (`layout:
/// cylinder`, x is arc length, the columns wrap). Up to four indenters — Hertz sphere,
/// line (cylinder or edge: Hertzian across, uniform along, at an orientation) or flat
/// punch — follow a scripted motion (press_hold_release, slide, roll, rotate,
/// stick_slip, load_steps). Each taxel's force is the pressure integrated over its
/// square; the frame's raw counts then carry the non-idealities of a real array: gain
/// and offset spread, saturating response, crosstalk, noise, drift, a 12-bit ADC
/// (optionally inverted, as on the Myrmex) and dead or stuck taxels. Each is a parameter
/// and `ideal: true` turns them all off. Effects the pipeline does not model (saturation of
/// another shape, hysteresis, random-walk and settling drift, area spread, a common-mode
/// temperature, far and longer one-sided crosstalk: tactile_mismatch.h) are off unless set;
/// `nonideal: lab` sets them all to the lab preset (docs/accuracy.md).
///
/// The truth port carries, per contact, the exact pressure-weighted centroid and normal
/// force of the part of the distribution on the sensor, its area, orientation, slip
/// state, tangential load and velocity. The true calibration (gains, offsets, drift,
/// nonlinearity, coupling, faulty taxels) is model().TrueCalibration(); the model is
/// TactileSimModel (stages/sim/tactile_sim_model.h), which tests use directly.
///
/// On a cylinder a contact's distribution is laid out in (arc length, axial) surface
/// coordinates: the tangent-plane picture, good while the contact is small against the
/// radius. `radius_m: 0` makes the columns go exactly once round, so contacts cross the
/// seam; a larger radius leaves a gap without taxels where contacts are lost.
///
/// Ports: out `frames` (TactileFrame, raw counts), out `truth` (ContactTruth).
///
///   left_array:
///     kind: TactileSim
///     params: {rows: 16, cols: 16, pitch_m: 0.005, rate_hz: 1000, seed: 1,
///              indenter: line, motion: rotate, angular_speed_rad_s: 0.5}

#include <cstdint>
#include <string_view>

#include "pipeline/config_error.h"
#include "pipeline/stage.h"
#include "stages/sim/tactile_sim_model.h"
#include "stages/sim/tactile_sim_params.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

class TactileSim final : public StageOf<TactileSim> {
 public:
  using Params = TactileSimParams;
  static constexpr std::string_view kKind = "TactileSim";
  static constexpr std::string_view kDoc =
      "simulated tactile array (sphere, line or punch indenters on a scripted motion, "
      "realistic non-idealities), with exact ground truth";

  explicit TactileSim(const Params& p);
  std::int64_t period_ns() const override { return period_ns_; }
  void Process() override;

  /// The pure model, for its true calibration.
  const TactileSimModel& model() const { return model_; }

  OutputPort<TactileFrame> frames{*this, "frames"};
  OutputPort<ContactTruth> truth{*this, "truth"};

 private:
  TactileSimModel model_;
  std::int64_t period_ns_;
  std::int64_t start_ns_ = -1;
  TactileFrame frame_;
  ContactTruth truth_;
};

}  // namespace vtp
