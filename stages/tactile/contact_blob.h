#pragma once
/// @file
/// Synthetic contacts for tests and benchmarks: an elliptical Hertzian pressure blob
/// averaged over each taxel's area, the way a real taxel integrates pressure (unlike
/// sampling at taxel centres).

#include <span>

namespace vtp {

/// p(u, v) = p0·sqrt(1 − (u/a)² − (v/b)²), (u, v) the position in the ellipse's axes
/// (u along the major axis at angle_rad from +x), p0 = 3F / (2π·a·b) so that the blob
/// integrates to force_n. Centre in the ContactTruth frame (metres from the centre of
/// taxel (0, 0), x along columns, y along rows).
struct HertzBlob {
  double x_m = 0;
  double y_m = 0;
  double force_n = 0;
  double a_m = 0;  ///< semi-axis along angle_rad
  double b_m = 0;  ///< the other semi-axis
  double angle_rad = 0;
};

/// Adds the blob's mean pressure over each taxel (subsamples × subsamples midpoints per
/// taxel) to `values`, a rows × cols row-major array of pressures in Pa.
void AddHertzBlob(const HertzBlob& blob, int rows, int cols, double pitch_m,
                  std::span<float> values, int subsamples = 16);

}  // namespace vtp
