#pragma once
/// @file
/// Convex polygons in a plane with a linear pressure field over them: the face contact
/// of a flat object face on a flat pad (stages/plant/prism_contact.h). Clipping by half-
/// planes (Sutherland–Hodgman), exact integrals of a linear field over the polygon (force,
/// first moments, area: a fan of triangles, each integrated in closed form), and the
/// exact force on each taxel of a grid (the polygon clipped to the taxel's square).
/// Fixed capacity, no allocation.

#include <array>
#include <span>

#include <Eigen/Core>

#include "stages/sim/tactile_contact_model.h"

namespace vtp {

/// A convex polygon, vertices in counter-clockwise or clockwise order (consistently).
struct ConvexPolygon {
  static constexpr int kMaxVertices = 16;
  std::array<Eigen::Vector2d, kMaxVertices> v{};
  int count = 0;

  void Add(const Eigen::Vector2d& p);
  bool empty() const { return count < 3; }
  /// Keeps the part where a·x + b·y + c ≥ 0.
  void ClipHalfPlane(double a, double b, double c);
  /// Keeps the part inside the axis-aligned box [x0, x1] × [y0, y1].
  void ClipBox(double x0, double x1, double y0, double y1);
};

/// p(x, y) = c0 + cx·x + cy·y.
struct LinearField {
  double c0 = 0;
  double cx = 0;
  double cy = 0;
  double At(const Eigen::Vector2d& p) const { return c0 + cx * p.x() + cy * p.y(); }
};

/// ∫ p dA, ∫ x·p dA, ∫ y·p dA and the area of `polygon` (exact for a linear p).
PatchMoments IntegrateLinear(const ConvexPolygon& polygon, const LinearField& p);

/// Adds to `force_n` (row-major rows × cols) the integral of `p` over `region` ∩ each
/// taxel's square; taxel (r, c) is centred on (c·pitch, r·pitch) as in TaxelGeometry,
/// and `region` is in those coordinates. Flat arrays only.
void AddLinearTaxelForces(const ConvexPolygon& region, const LinearField& p,
                          const TaxelGeometry& grid, std::span<double> force_n);

}  // namespace vtp
