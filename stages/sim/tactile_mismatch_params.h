#pragma once
/// @file
/// TactileSim's model-mismatch non-idealities: effects of a real array that the pipeline's
/// calibration (stages/tactile/calibration_fit.h) and drift follower do NOT model, so that
/// accuracy measured through them is not the simulator checking its own forms. Every one is
/// off by default (TactileSim then renders exactly what it rendered before they existed);
/// `nonideal: lab` switches them all on at the magnitudes of TactileMismatchParams::Lab()
/// (docs/accuracy.md states each). The forward model is in tactile_mismatch.h.

#include <string>
#include <string_view>

namespace vtp {

/// Names `saturation_shape` accepts.
inline constexpr std::string_view kSaturationShapeNames = "exponential, rational, tanh";
/// Names `nonideal` accepts.
inline constexpr std::string_view kNonidealPresetNames = "none, lab";

/// The shape of the saturating response R(P) (p_sat = saturation_pressure_pa).
enum class SaturationShape {
  kExponential,  ///< p_sat·(1 − exp(−P/p_sat)): the calibration fit's own form
  kRational,     ///< P / (1 + P/p_sat)
  kTanh,         ///< p_sat·tanh(P/p_sat)
};

/// False when `name` is not one of kSaturationShapeNames.
bool ParseSaturationShape(std::string_view name, SaturationShape& out);

struct TactileMismatchParams {
  std::string nonideal = "none";
  std::string saturation_shape = "exponential";
  double hysteresis_ratio = 0;
  double hysteresis_tau_s = 1.0;
  double drift_walk_counts_per_sqrt_s = 0;
  double drift_settle_counts = 0;
  double drift_settle_tau_s = 300;
  double area_spread = 0;
  double thermal_offset_counts = 0;
  double thermal_gain = 0;
  double thermal_period_s = 600;
  double coupling_far_ratio = 0;
  double scan_ghost_decay = 0;

  /// The lab preset: magnitudes of a piezoresistive array in a lab (docs/accuracy.md).
  static TactileMismatchParams Lab();
  /// True when every effect is off (the default).
  bool AllOff() const;
  /// The sum over a taxel's far neighbours of coupling_far_ratio's weights (√2/d)³ for
  /// d ∈ [√2, 3] pitches: their total coupling is coupling_far_ratio × this.
  static double FarWeightSum();

  template <class V>
  void Visit(V& v) {
    v("nonideal", nonideal,
      "model-mismatch preset: none (the parameters below as given) | lab (sets every one "
      "of them to its lab value, docs/accuracy.md)")
        .Satisfies("one of: " + std::string(kNonidealPresetNames),
                   [](const std::string& n) { return n == "none" || n == "lab"; });
    v("saturation_shape", saturation_shape,
      "response curve: exponential p_sat·(1 − exp(−P/p_sat)) | rational P/(1 + P/p_sat) | "
      "tanh p_sat·tanh(P/p_sat)")
        .Satisfies("one of: " + std::string(kSaturationShapeNames), [](const std::string& n) {
          SaturationShape s;
          return ParseSaturationShape(n, s);
        });
    v("hysteresis_ratio", hysteresis_ratio,
      "unloading reads high by this × (the taxel's decaying load memory − its load)")
        .InRange(0.0, 0.5);
    v("hysteresis_tau_s", hysteresis_tau_s, "time constant of the hysteresis' load memory")
        .Positive()
        .Below(1e6);
    v("drift_walk_counts_per_sqrt_s", drift_walk_counts_per_sqrt_s,
      "per-taxel random-walk drift: its standard deviation grows by this per √s")
        .InRange(0.0, 100.0);
    v("drift_settle_counts", drift_settle_counts,
      "per-taxel slow exponential settling A_i·(1 − exp(−t/tau)), A_i uniform in "
      "±[0.5, 1.5] × this")
        .InRange(0.0, 1000.0);
    v("drift_settle_tau_s", drift_settle_tau_s, "time constant of the settling drift")
        .Positive()
        .Below(1e7);
    v("area_spread", area_spread,
      "per-taxel sensing area: each senses a centred square of side s_i·pitch, "
      "s_i = 1 − |area_spread·N(0,1)| (at least 0.5)")
        .InRange(0.0, 0.3);
    v("thermal_offset_counts", thermal_offset_counts,
      "common-mode (temperature-like) offset: every taxel shifts by this × T(t), |T| <= 1")
        .InRange(0.0, 1000.0);
    v("thermal_gain", thermal_gain, "common-mode relative gain change at |T| = 1")
        .InRange(0.0, 0.5);
    v("thermal_period_s", thermal_period_s,
      "period of T(t) = 0.7·sin(2πt/P + φ1) + 0.3·sin(2πt/(0.37·P) + φ2), phases by seed")
        .Positive()
        .Below(1e9);
    v("coupling_far_ratio", coupling_far_ratio,
      "distance-dependent crosstalk: each taxel also receives this × (√2/d)³ × the pressure "
      "of every taxel at d ∈ [√2, 3] pitches")
        .InRange(0.0, 0.05);
    v("scan_ghost_decay", scan_ghost_decay,
      "the scan ghost reaches k <= 4 columns back with scan_ghost_ratio × this^(k − 1) "
      "(0: the predecessor only)")
        .InRange(0.0, 0.9);
  }
};

}  // namespace vtp
