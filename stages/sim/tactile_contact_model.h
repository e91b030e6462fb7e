#pragma once
/// @file
/// Pressure distributions of TactileSim's indenters, integrated two ways: over each
/// taxel's square (what the sensor measures) and exactly over the sensor's area (the
/// truth).
///
/// A PressurePatch is one contact's distribution in coordinates centred on the contact,
/// u along its major axis (at `orientation_rad` from +x), v across:
///   sphere  p = p0·sqrt(1 − r²/a²),                     p0 = 3F / (2πa²)   (Hertz)
///   line    p = p0·sqrt(1 − u²/l² − v²/b²),             p0 = 3F / (2πlb)
///           a cylinder or edge of length 2l: Hertzian across, elliptical along
///   punch   p = F / (πa²) for r ≤ a   (a flat face on a thin skin: no edge singularity)
///
/// Taxel forces: the Hertz patches are integrated in closed form along one axis of the
/// grid and on n midpoint lines per taxel along the other (the patch's longer extent, so
/// the sampled marginal is a wide parabola); the punch is exact (disc ∩ square area).
/// Truth: closed forms when the patch lies wholly on the sensor; otherwise the part on
/// the sensor is a convex polygon in the patch's unit-disc frame, integrated in polar
/// coordinates (radial integral in closed form, angular by Gauss–Legendre split at every
/// kink), to ~1e-9 relative.

#include <cstdint>
#include <span>

#include "stages/sim/tactile_sim_params.h"

namespace vtp {

/// One contact's pressure distribution, centred on the contact.
struct PressurePatch {
  IndenterShape shape = IndenterShape::kNone;
  double force_n = 0;           ///< total normal force, on or off the sensor
  double half_length_m = 0;     ///< semi-axis along u (sphere, punch: the radius a)
  double half_width_m = 0;      ///< semi-axis along v (sphere, punch: the radius a)
  double orientation_rad = 0;   ///< u axis from +x
  double peak_pressure_pa = 0;  ///< p0

  /// Pressure at (dx, dy) from the centre.
  double PressurePa(double dx_m, double dy_m) const;
  /// Half-sizes of the axis-aligned box holding the patch.
  double ExtentXM() const;
  double ExtentYM() const;
  /// Area of the whole contact.
  double AreaM2() const;
};

/// A Hertz sphere contact of radius `radius_m`.
PressurePatch MakeSpherePatch(double force_n, double radius_m);
/// A line contact `length_m` long and 2 × `half_width_m` wide, axis at `orientation_rad`.
PressurePatch MakeLinePatch(double force_n, double half_width_m, double length_m,
                            double orientation_rad);
/// A uniform disc of radius `radius_m`.
PressurePatch MakePunchPatch(double force_n, double radius_m);

/// Integrals of a patch over a region, in patch-centred coordinates.
struct PatchMoments {
  double force_n = 0;             ///< ∫ p dA
  double first_moment_x_n_m = 0;  ///< ∫ x·p dA
  double first_moment_y_n_m = 0;  ///< ∫ y·p dA
  double area_m2 = 0;             ///< area of the patch's support inside the region

  PatchMoments& operator+=(const PatchMoments& o);
};

/// Integrates `patch` over the rectangle [x0, x1] × [y0, y1] (patch-centred, metres).
PatchMoments IntegrateOverRect(const PressurePatch& patch, double x0_m, double x1_m, double y0_m,
                               double y1_m);

/// The taxel grid: taxel (r, c) is the square of side pitch centred on (c·pitch, r·pitch).
/// On a cylinder x is periodic with period `circumference_m` (0: flat, not periodic).
struct TaxelGeometry {
  int rows = 0;
  int cols = 0;
  double pitch_m = 0;
  double circumference_m = 0;
  int subsamples = 1;  ///< midpoint lines per taxel along the sampled axis

  /// dx reduced to [−C/2, C/2) on a cylinder; unchanged on a flat array.
  double WrapX(double dx_m) const;
  /// True when the columns cover the whole circumference, so column 0 neighbours the last.
  bool WrapsColumns() const;
};

/// Adds to `forces_n[r·cols + c]` the force of `patch` centred at (x_m, y_m) on each
/// taxel's square. Touches only taxels near the patch; allocates nothing.
void AddTaxelForces(const PressurePatch& patch, double x_m, double y_m, const TaxelGeometry& g,
                    std::span<double> forces_n);

/// What the sensor's area holds of `patch` centred at (x_m, y_m): force, area and first
/// moments about the centre. On a cylinder the sensor is repeated every circumference.
PatchMoments IntegrateOnSensor(const PressurePatch& patch, double x_m, double y_m,
                               const TaxelGeometry& g);

}  // namespace vtp
