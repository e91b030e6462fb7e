#include "stages/plant/convex_polygon.h"

#include <algorithm>
#include <cmath>

#include "pipeline/check.h"

namespace vtp {

void ConvexPolygon::Add(const Eigen::Vector2d& p) {
  VTP_CHECK(count < kMaxVertices);
  v[static_cast<std::size_t>(count++)] = p;
}

void ConvexPolygon::ClipHalfPlane(double a, double b, double c) {
  if (count == 0) return;
  ConvexPolygon out;
  const auto side = [&](const Eigen::Vector2d& p) { return a * p.x() + b * p.y() + c; };
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector2d& p = v[static_cast<std::size_t>(i)];
    const Eigen::Vector2d& q = v[static_cast<std::size_t>((i + 1) % count)];
    const double sp = side(p), sq = side(q);
    if (sp >= 0) out.Add(p);
    if ((sp > 0 && sq < 0) || (sp < 0 && sq > 0)) out.Add(p + (q - p) * (sp / (sp - sq)));
  }
  *this = out;
}

void ConvexPolygon::ClipBox(double x0, double x1, double y0, double y1) {
  ClipHalfPlane(1, 0, -x0);
  ClipHalfPlane(-1, 0, x1);
  ClipHalfPlane(0, 1, -y0);
  ClipHalfPlane(0, -1, y1);
}

PatchMoments IntegrateLinear(const ConvexPolygon& polygon, const LinearField& p) {
  PatchMoments m;
  if (polygon.empty()) return m;
  const Eigen::Vector2d& a = polygon.v[0];
  const double fa = p.At(a);
  for (int i = 1; i + 1 < polygon.count; ++i) {
    const Eigen::Vector2d& b = polygon.v[static_cast<std::size_t>(i)];
    const Eigen::Vector2d& c = polygon.v[static_cast<std::size_t>(i + 1)];
    const double fb = p.At(b), fc = p.At(c);
    const double area = 0.5 * ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
    const double sum_f = fa + fb + fc;
    m.area_m2 += area;
    m.force_n += area * sum_f / 3;
    // ∫ x·f over a triangle = A/12 · (Σ xᵢfᵢ + Σxᵢ · Σfᵢ), f linear.
    m.first_moment_x_n_m +=
        area / 12 * (a.x() * fa + b.x() * fb + c.x() * fc + (a.x() + b.x() + c.x()) * sum_f);
    m.first_moment_y_n_m +=
        area / 12 * (a.y() * fa + b.y() * fb + c.y() * fc + (a.y() + b.y() + c.y()) * sum_f);
  }
  if (m.area_m2 < 0) {  // clockwise vertices
    m.area_m2 = -m.area_m2;
    m.force_n = -m.force_n;
    m.first_moment_x_n_m = -m.first_moment_x_n_m;
    m.first_moment_y_n_m = -m.first_moment_y_n_m;
  }
  return m;
}

void AddLinearTaxelForces(const ConvexPolygon& region, const LinearField& p,
                          const TaxelGeometry& grid, std::span<double> force_n) {
  VTP_CHECK(force_n.size() >= static_cast<std::size_t>(grid.rows * grid.cols));
  if (region.empty()) return;
  double lo_x = region.v[0].x(), hi_x = lo_x, lo_y = region.v[0].y(), hi_y = lo_y;
  for (int i = 1; i < region.count; ++i) {
    const Eigen::Vector2d& q = region.v[static_cast<std::size_t>(i)];
    lo_x = std::min(lo_x, q.x());
    hi_x = std::max(hi_x, q.x());
    lo_y = std::min(lo_y, q.y());
    hi_y = std::max(hi_y, q.y());
  }
  const double h = grid.pitch_m;
  const int c0 = std::max(0, static_cast<int>(std::floor(lo_x / h + 0.5)));
  const int c1 = std::min(grid.cols - 1, static_cast<int>(std::floor(hi_x / h + 0.5)));
  const int r0 = std::max(0, static_cast<int>(std::floor(lo_y / h + 0.5)));
  const int r1 = std::min(grid.rows - 1, static_cast<int>(std::floor(hi_y / h + 0.5)));
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      ConvexPolygon cell = region;
      cell.ClipBox((c - 0.5) * h, (c + 0.5) * h, (r - 0.5) * h, (r + 0.5) * h);
      const double f = IntegrateLinear(cell, p).force_n;
      if (f > 0) force_n[static_cast<std::size_t>(r * grid.cols + c)] += f;
    }
  }
}

}  // namespace vtp
