#pragma once
/// @file
/// The tapered prism of PlantSim (`object: prism`) against a flat pad: its geometry, mass
/// and lowest point, and the face contact with the pad.
///
/// Geometry in O (z_O the axis, O at mid-height): a square cross-section whose half-side
/// is w(s) = w0 − s·tan θ at height s ∈ [−H/2, H/2] (w0 = object_radius_m, θ =
/// prism_taper_rad: wider at the base for θ > 0). The four side faces face ±x_O and ±y_O;
/// face d's outward normal is (d + tan θ·z_O)/√(1 + tan²θ).
///
/// Face contact (Winkler foundation: a thin compliant skin on the pad): of the four side
/// faces the one whose outward normal points most against the pad's normal z_S is the
/// touching one; the penetration over the pad, pen(x, y) = −z_face(x, y), is linear; the
/// pressure is prism_face_stiffness_pa_m × pen where pen > 0, over the face's projection
/// clipped to the array. Force, centroid and area are exact integrals of that field over
/// that convex polygon, and so is each taxel's force (convex_polygon.h). An edge or a
/// corner against the pad (no face within 78° of facing it) is not modelled: no contact.

#include <Eigen/Geometry>

#include "stages/plant/convex_polygon.h"

namespace vtp {

struct PrismShape {
  double half_width_m = 0.02;  ///< w0, at mid-height
  double height_m = 0.1;
  double taper_rad = 0.05;  ///< θ, each face's inclination to the axis
  /// Half-side at height s (m from mid-height).
  double HalfWidthAt(double s_m) const;
  double VolumeM3() const;
  /// Height of the lowest corner above z = 0 of W.
  double LowestZ(const Eigen::Isometry3d& X_WO) const;
};

/// One finger's face contact, in sensor-surface coordinates (metres from the centre of
/// taxel (0, 0), as ContactTruth).
struct PrismFaceContact {
  bool in_contact = false;
  ConvexPolygon region;  ///< where the face presses the array
  LinearField pressure;  ///< Pa over the surface coordinates
  double force_n = 0;    ///< ∫ pressure over region
  Eigen::Vector2d centroid_m = Eigen::Vector2d::Zero();
  double area_m2 = 0;
  double max_penetration_m = 0;
  double orientation_rad = 0;  ///< the prism's axis projected on the pad, from +x
  double length_m = 0;         ///< the region's extent along that axis
};

/// The face contact for the prism at X_SO (object in the sensor frame S: origin at the
/// array's centre, z_S toward the object) on a flat array of rows × cols at `pitch_m`.
PrismFaceContact FaceContactOnPad(const PrismShape& prism, const Eigen::Isometry3d& X_SO, int rows,
                                  int cols, double pitch_m, double stiffness_pa_m);

}  // namespace vtp
