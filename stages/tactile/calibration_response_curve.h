#pragma once
/// @file
/// A flexible monotone response curve for FitCalibration (CalibrationFitOptions::
/// response_shape = kMonotone): the sensor's pressure → linearised-reading curve R(q) when
/// its saturation is not the exponential the default fit assumes (a tanh, a rational).
///
///   R(q) = ∫₀^q s(u) du,   s = the linear interpolation of slopes s_k > 0 at the knots
///                          q_k = k·h, k = 0..K (constant s_0 below 0, s_K past q_K)
///
/// R is piecewise quadratic, continuous with its slope, R(0) = 0, and increasing by
/// construction: the fit's unknowns are θ_k = ln s_k, so every slope stays positive
/// whatever the step. s_0 = 1 (θ_0 = 0, not fitted): the per-taxel gain is the slope at
/// zero load, as with the exponential. A shared shape: one curve for every taxel.

#include <vector>

namespace vtp {

class MonotoneResponseCurve {
 public:
  MonotoneResponseCurve() = default;
  /// `knot_spacing` h > 0, `slopes` s_0..s_K (K ≥ 1), every one > 0 and finite.
  /// Throws std::invalid_argument otherwise.
  MonotoneResponseCurve(double knot_spacing, std::vector<double> slopes);

  bool empty() const { return slopes_.empty(); }
  int segments() const { return static_cast<int>(slopes_.size()) - 1; }
  double knot_spacing() const { return spacing_; }
  /// The last knot, K·h: the end of the range the curve was fitted over.
  double range() const { return spacing_ * segments(); }
  const std::vector<double>& slopes() const { return slopes_; }

  double Value(double q) const;
  double Slope(double q) const;
  /// dR/ds_k at q for k = 0..K, into `d` (resized to K + 1).
  void SlopeDerivatives(double q, std::vector<double>& d) const;

 private:
  /// The segment j of q > 0 (q_j ≤ q < q_j+1), or K past the last knot (and for NaN).
  int Segment(double q) const;

  double spacing_ = 0;
  std::vector<double> slopes_;
  std::vector<double> cumulative_;  ///< R(q_k)
};

}  // namespace vtp
