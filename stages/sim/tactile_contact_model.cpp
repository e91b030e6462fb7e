#include "stages/sim/tactile_contact_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "pipeline/check.h"

namespace vtp {
namespace {

constexpr int kGaussPoints = 16;
constexpr int kMaxSubsamples = 32;

/// Gauss–Legendre nodes and weights on [−1, 1], computed once by Newton's method.
struct GaussRule {
  std::array<double, kGaussPoints> node{};
  std::array<double, kGaussPoints> weight{};
};

const GaussRule& Gauss() {
  static const GaussRule rule = [] {
    GaussRule g;
    constexpr int n = kGaussPoints;
    for (int i = 0; i < n; ++i) {
      double z = std::cos(M_PI * (i + 0.75) / (n + 0.5));
      double derivative = 1;
      for (int iteration = 0; iteration < 100; ++iteration) {
        double p1 = 1, p2 = 0;
        for (int j = 1; j <= n; ++j) {
          const double p3 = p2;
          p2 = p1;
          p1 = ((2 * j - 1) * z * p2 - (j - 1) * p3) / j;
        }
        derivative = n * (z * p1 - p2) / (z * z - 1);
        const double step = p1 / derivative;
        z -= step;
        if (std::abs(step) < 1e-16) break;
      }
      g.node[static_cast<std::size_t>(i)] = z;
      g.weight[static_cast<std::size_t>(i)] = 2 / ((1 - z * z) * derivative * derivative);
    }
    return g;
  }();
  return rule;
}

/// ∫₀ᵗ sqrt(r² − τ²) dτ for t clamped to [−r, r]: the area under a half-disc.
double HalfDiscArea(double t, double r) {
  if (t <= -r) return -0.25 * M_PI * r * r;
  if (t >= r) return 0.25 * M_PI * r * r;
  return 0.5 * (t * std::sqrt(r * r - t * t) + r * r * std::asin(t / r));
}

struct Vec2 {
  double x = 0;
  double y = 0;
};

/// ∫₀^R p(ρ)·ρ dρ and ∫₀^R p(ρ)·ρ² dρ on the unit disc with p0 = 1, in closed form.
void UnitRadial(bool hertz, double r, double& m0, double& m1) {
  r = std::min(r, 1.0);
  if (hertz) {  // p = sqrt(1 − ρ²); ρ = sin τ
    const double c = std::max(0.0, 1 - r * r);
    const double tau = std::asin(r);
    m0 = (1 - c * std::sqrt(c)) / 3;
    m1 = (tau / 2 - std::sin(4 * tau) / 8) / 4;
  } else {  // p = 1
    m0 = r * r / 2;
    m1 = r * r * r / 3;
  }
}

/// The unit-disc profile (Hertz or uniform) integrated over a convex counter-clockwise
/// quadrilateral, in polar coordinates about the centre: for each angle the radial
/// integral is closed-form; the angular one is Gauss–Legendre between the angles where
/// the integrand has a kink (vertices, circle–edge crossings).
PatchMoments IntegrateUnitDisc(const std::array<Vec2, 4>& poly, bool hertz) {
  std::array<Vec2, 4> normal{};
  std::array<double, 4> offset{};
  std::array<double, 16> angles{};
  int count = 0;
  const auto add = [&](double x, double y) {
    double phi = std::atan2(y, x);
    if (phi < 0) phi += 2 * M_PI;
    angles[static_cast<std::size_t>(count++)] = phi;
  };
  angles[static_cast<std::size_t>(count++)] = 0;
  angles[static_cast<std::size_t>(count++)] = 2 * M_PI;
  for (std::size_t k = 0; k < 4; ++k) {
    const Vec2& p = poly[k];
    const Vec2& q = poly[(k + 1) % 4];
    normal[k] = {q.y - p.y, p.x - q.x};  // outward for a counter-clockwise polygon
    offset[k] = normal[k].x * p.x + normal[k].y * p.y;
    add(p.x, p.y);
    const double length = std::hypot(normal[k].x, normal[k].y);
    if (length == 0) continue;
    const double dist = offset[k] / length;
    if (std::abs(dist) >= 1) continue;
    const Vec2 n{normal[k].x / length, normal[k].y / length};
    const double h = std::sqrt(1 - dist * dist);
    add(n.x * dist - h * n.y, n.y * dist + h * n.x);
    add(n.x * dist + h * n.y, n.y * dist - h * n.x);
  }
  std::sort(angles.begin(), angles.begin() + count);

  const GaussRule& g = Gauss();
  PatchMoments m;
  for (int k = 0; k + 1 < count; ++k) {
    const double lo = angles[static_cast<std::size_t>(k)];
    const double hi = angles[static_cast<std::size_t>(k + 1)];
    if (hi - lo < 1e-15) continue;
    const double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
    for (int i = 0; i < kGaussPoints; ++i) {
      const double phi = mid + half * g.node[static_cast<std::size_t>(i)];
      const double dx = std::cos(phi), dy = std::sin(phi);
      double t_in = 0, t_out = 1;
      bool outside = false;
      for (std::size_t e = 0; e < 4; ++e) {
        const double nd = normal[e].x * dx + normal[e].y * dy;
        if (nd > 0) {
          t_out = std::min(t_out, offset[e] / nd);
        } else if (nd < 0) {
          t_in = std::max(t_in, offset[e] / nd);
        } else if (offset[e] < 0) {
          outside = true;
        }
      }
      if (outside || t_out <= t_in) continue;
      double out0, out1, in0, in1;
      UnitRadial(hertz, t_out, out0, out1);
      UnitRadial(hertz, t_in, in0, in1);
      const double w = half * g.weight[static_cast<std::size_t>(i)];
      m.force_n += w * (out0 - in0);
      m.first_moment_x_n_m += w * dx * (out1 - in1);
      m.first_moment_y_n_m += w * dy * (out1 - in1);
      m.area_m2 += w * 0.5 * (t_out * t_out - t_in * t_in);
    }
  }
  return m;
}

/// The columns a patch of half-width `ex` centred at x reaches, with their offsets.
struct ActiveColumns {
  int count = 0;
  std::array<int, 32> col{};
  std::array<double, 32> dx_m{};  ///< column centre − patch centre (wrapped)
};

void FindColumns(const TaxelGeometry& g, double x, double ex, ActiveColumns& out) {
  out.count = 0;
  for (int c = 0; c < g.cols; ++c) {
    const double dx = g.WrapX(c * g.pitch_m - x);
    if (std::abs(dx) > ex + 0.5 * g.pitch_m) continue;
    out.col[static_cast<std::size_t>(out.count)] = c;
    out.dx_m[static_cast<std::size_t>(out.count++)] = dx;
  }
}

/// The rows [lo, hi] a patch of half-height `ey` centred at y reaches; lo > hi if none.
void FindRows(const TaxelGeometry& g, double y, double ey, int& lo, int& hi) {
  const double first = std::floor((y - ey) / g.pitch_m + 0.5);
  const double last = std::floor((y + ey) / g.pitch_m + 0.5);
  lo = static_cast<int>(std::clamp(first, 0.0, static_cast<double>(g.rows)));
  hi = static_cast<int>(std::clamp(last, -1.0, static_cast<double>(g.rows - 1)));
}

/// The Hertz ellipse's quadratic form Q = C·dx² + 2B·dx·dy + A·dy² (p = p0·sqrt(1 − Q)).
struct HertzForm {
  double a = 0, b = 0, c = 0, det = 0;
  explicit HertzForm(const PressurePatch& p) {
    const double cs = std::cos(p.orientation_rad), sn = std::sin(p.orientation_rad);
    const double il2 = 1 / (p.half_length_m * p.half_length_m);
    const double iw2 = 1 / (p.half_width_m * p.half_width_m);
    a = sn * sn * il2 + cs * cs * iw2;
    b = cs * sn * (il2 - iw2);
    c = cs * cs * il2 + sn * sn * iw2;
    det = il2 * iw2;
  }
};

/// Hertz patch: exact along y, n midpoint lines per taxel along x. At fixed dx,
/// 1 − Q = R² − A·t² with t = dy + (B/A)·dx and R² = 1 − (det/A)·dx², so the column
/// integral is p0·sqrt(A) times a half-disc area of radius R/sqrt(A).
void HertzExactAlongY(const PressurePatch& p, double y, const TaxelGeometry& g,
                      const ActiveColumns& cols, int r_lo, int r_hi, std::span<double> forces) {
  const HertzForm q(p);
  const int n = g.subsamples;
  const double pitch = g.pitch_m, line_width = pitch / n;
  const double scale = p.peak_pressure_pa * std::sqrt(q.a) * line_width;
  for (int k = 0; k < cols.count; ++k) {
    const int c = cols.col[static_cast<std::size_t>(k)];
    for (int s = 0; s < n; ++s) {
      const double dx = cols.dx_m[static_cast<std::size_t>(k)] + ((s + 0.5) / n - 0.5) * pitch;
      const double r2 = 1 - q.det / q.a * dx * dx;
      if (r2 <= 0) continue;
      const double half_chord = std::sqrt(r2 / q.a), shift = q.b / q.a * dx - y;
      double prev = HalfDiscArea((r_lo - 0.5) * pitch + shift, half_chord);
      for (int r = r_lo; r <= r_hi; ++r) {
        const double next = HalfDiscArea((r + 0.5) * pitch + shift, half_chord);
        forces[static_cast<std::size_t>(r * g.cols + c)] += scale * (next - prev);
        prev = next;
      }
    }
  }
}

/// Hertz patch: exact along x, n midpoint lines per taxel along y (as above, x ↔ y).
void HertzExactAlongX(const PressurePatch& p, double y, const TaxelGeometry& g,
                      const ActiveColumns& cols, int r_lo, int r_hi, std::span<double> forces) {
  const HertzForm q(p);
  const int n = g.subsamples;
  const double pitch = g.pitch_m, line_width = pitch / n;
  const double scale = p.peak_pressure_pa * std::sqrt(q.c) * line_width;
  for (int r = r_lo; r <= r_hi; ++r) {
    for (int s = 0; s < n; ++s) {
      const double dy = r * pitch - y + ((s + 0.5) / n - 0.5) * pitch;
      const double r2 = 1 - q.det / q.c * dy * dy;
      if (r2 <= 0) continue;
      const double half_chord = std::sqrt(r2 / q.c), shift = q.b / q.c * dy;
      for (int k = 0; k < cols.count; ++k) {
        const double dx = cols.dx_m[static_cast<std::size_t>(k)] + shift;
        const double integral =
            HalfDiscArea(dx + 0.5 * pitch, half_chord) - HalfDiscArea(dx - 0.5 * pitch, half_chord);
        const int c = cols.col[static_cast<std::size_t>(k)];
        forces[static_cast<std::size_t>(r * g.cols + c)] += scale * integral;
      }
    }
  }
}

/// Area of the disc of radius a (centred at the origin) with x ≤ X and y ≤ Y.
double DiscCornerArea(double x_max, double y_max, double a) {
  if (x_max <= -a || y_max <= -a) return 0;
  // ∫ from −a to x of sqrt(a² − τ²)
  const auto under = [a](double x) { return HalfDiscArea(x, a) + 0.25 * M_PI * a * a; };
  const double x = std::min(x_max, a);
  if (y_max >= a) return 2 * under(x);
  // The chord y = Y meets the circle at ±xy; between, a column holds [−h, Y], outside
  // it [−h, h] when Y > 0 and nothing when Y < 0.
  const double xy = std::sqrt(a * a - y_max * y_max);
  double area = 0;
  if (y_max > 0) area += 2 * under(std::min(x, -xy));
  if (x > -xy) {
    const double end = std::min(x, xy);
    area += y_max * (end + xy) + under(end) - under(-xy);
  }
  if (x > xy && y_max > 0) area += 2 * (under(x) - under(xy));
  return area;
}

/// Punch: pressure × the exact area of disc ∩ taxel square.
void PunchExact(const PressurePatch& p, double y, const TaxelGeometry& g, const ActiveColumns& cols,
                int r_lo, int r_hi, std::span<double> forces) {
  const double a = p.half_length_m, half = 0.5 * g.pitch_m;
  for (int k = 0; k < cols.count; ++k) {
    const double dx = cols.dx_m[static_cast<std::size_t>(k)];
    const int c = cols.col[static_cast<std::size_t>(k)];
    const double y0 = (r_lo - 0.5) * g.pitch_m - y;
    double lo_prev = DiscCornerArea(dx - half, y0, a), hi_prev = DiscCornerArea(dx + half, y0, a);
    for (int r = r_lo; r <= r_hi; ++r) {
      const double y1 = (r + 0.5) * g.pitch_m - y;
      const double lo = DiscCornerArea(dx - half, y1, a), hi = DiscCornerArea(dx + half, y1, a);
      forces[static_cast<std::size_t>(r * g.cols + c)] +=
          p.peak_pressure_pa * ((hi - lo) - (hi_prev - lo_prev));
      lo_prev = lo;
      hi_prev = hi;
    }
  }
}

}  // namespace

double PressurePatch::PressurePa(double dx_m, double dy_m) const {
  if (shape == IndenterShape::kNone) return 0;
  if (shape == IndenterShape::kPunch) {
    return dx_m * dx_m + dy_m * dy_m < half_length_m * half_length_m ? peak_pressure_pa : 0;
  }
  const double c = std::cos(orientation_rad), s = std::sin(orientation_rad);
  const double u = (c * dx_m + s * dy_m) / half_length_m;
  const double v = (-s * dx_m + c * dy_m) / half_width_m;
  const double q = 1 - u * u - v * v;
  return q > 0 ? peak_pressure_pa * std::sqrt(q) : 0;
}

double PressurePatch::ExtentXM() const {
  const double c = std::cos(orientation_rad), s = std::sin(orientation_rad);
  return std::hypot(half_length_m * c, half_width_m * s);  // the ellipse's bounding box
}

double PressurePatch::ExtentYM() const {
  const double c = std::cos(orientation_rad), s = std::sin(orientation_rad);
  return std::hypot(half_length_m * s, half_width_m * c);
}

double PressurePatch::AreaM2() const {
  return shape == IndenterShape::kNone ? 0 : M_PI * half_length_m * half_width_m;
}

PressurePatch MakeSpherePatch(double force_n, double radius_m) {
  return {IndenterShape::kSphere,
          force_n,
          radius_m,
          radius_m,
          0,
          3 * force_n / (2 * M_PI * radius_m * radius_m)};
}

PressurePatch MakeLinePatch(double force_n, double half_width_m, double length_m,
                            double orientation_rad) {
  const double half_length_m = 0.5 * length_m;
  return {IndenterShape::kLine, force_n,
          half_length_m,        half_width_m,
          orientation_rad,      3 * force_n / (2 * M_PI * half_length_m * half_width_m)};
}

PressurePatch MakePunchPatch(double force_n, double radius_m) {
  return {IndenterShape::kPunch,
          force_n,
          radius_m,
          radius_m,
          0,
          force_n / (M_PI * radius_m * radius_m)};
}

PatchMoments& PatchMoments::operator+=(const PatchMoments& o) {
  force_n += o.force_n;
  first_moment_x_n_m += o.first_moment_x_n_m;
  first_moment_y_n_m += o.first_moment_y_n_m;
  area_m2 += o.area_m2;
  return *this;
}

PatchMoments IntegrateOverRect(const PressurePatch& patch, double x0_m, double x1_m, double y0_m,
                               double y1_m) {
  if (patch.shape == IndenterShape::kNone || !(patch.half_length_m > 0) ||
      !(patch.half_width_m > 0)) {
    return {};
  }
  const double ex = patch.ExtentXM(), ey = patch.ExtentYM();
  // Clip the rectangle to the patch's box: the same integral, with finite bounds.
  x0_m = std::max(x0_m, -ex);
  x1_m = std::min(x1_m, ex);
  y0_m = std::max(y0_m, -ey);
  y1_m = std::min(y1_m, ey);
  if (!(x1_m > x0_m && y1_m > y0_m)) return {};
  if (x0_m <= -ex && x1_m >= ex && y0_m <= -ey && y1_m >= ey) {
    return {patch.force_n, 0, 0, patch.AreaM2()};  // wholly inside: exact by symmetry
  }
  // In the unit-disc frame (u/l, v/b) the rectangle is a counter-clockwise parallelogram.
  const double c = std::cos(patch.orientation_rad), s = std::sin(patch.orientation_rad);
  const double l = patch.half_length_m, b = patch.half_width_m;
  const double xs[4] = {x0_m, x1_m, x1_m, x0_m}, ys[4] = {y0_m, y0_m, y1_m, y1_m};
  std::array<Vec2, 4> poly{};
  for (std::size_t i = 0; i < 4; ++i) {
    poly[i] = {(c * xs[i] + s * ys[i]) / l, (-s * xs[i] + c * ys[i]) / b};
  }
  const PatchMoments unit = IntegrateUnitDisc(poly, patch.shape != IndenterShape::kPunch);
  const double p0 = patch.peak_pressure_pa;
  const double mu = p0 * l * l * b * unit.first_moment_x_n_m;
  const double mv = p0 * l * b * b * unit.first_moment_y_n_m;
  return {p0 * l * b * unit.force_n, c * mu - s * mv, s * mu + c * mv, l * b * unit.area_m2};
}

double TaxelGeometry::WrapX(double dx_m) const {
  if (circumference_m <= 0) return dx_m;
  return dx_m - circumference_m * std::floor(dx_m / circumference_m + 0.5);
}

bool TaxelGeometry::WrapsColumns() const {
  return circumference_m > 0 && cols * pitch_m >= circumference_m * (1 - 1e-9);
}

void AddTaxelForces(const PressurePatch& patch, double x_m, double y_m, const TaxelGeometry& g,
                    std::span<double> forces_n) {
  VTP_CHECK(g.subsamples >= 1 && g.subsamples <= kMaxSubsamples);
  VTP_CHECK(g.cols >= 1 && g.cols <= 32);
  VTP_CHECK(forces_n.size() >= static_cast<std::size_t>(g.rows * g.cols));
  if (patch.shape == IndenterShape::kNone || !(patch.force_n > 0)) return;
  const double ex = patch.ExtentXM(), ey = patch.ExtentYM();
  ActiveColumns cols;
  FindColumns(g, x_m, ex, cols);
  int r_lo, r_hi;
  FindRows(g, y_m, ey, r_lo, r_hi);
  if (cols.count == 0 || r_lo > r_hi) return;
  if (patch.shape == IndenterShape::kPunch) {
    PunchExact(patch, y_m, g, cols, r_lo, r_hi, forces_n);
  } else if (ex >= ey) {  // sample along the longer extent
    HertzExactAlongY(patch, y_m, g, cols, r_lo, r_hi, forces_n);
  } else {
    HertzExactAlongX(patch, y_m, g, cols, r_lo, r_hi, forces_n);
  }
}

PatchMoments IntegrateOnSensor(const PressurePatch& patch, double x_m, double y_m,
                               const TaxelGeometry& g) {
  const double half = 0.5 * g.pitch_m;
  const double y0 = -half - y_m, y1 = (g.rows - 0.5) * g.pitch_m - y_m;
  if (g.circumference_m <= 0) {
    return IntegrateOverRect(patch, -half - x_m, (g.cols - 0.5) * g.pitch_m - x_m, y0, y1);
  }
  // Periodic in x: what lies within half a turn either side of the centre, as the taxel
  // integration sees it (TaxelGeometry::WrapX).
  const double turn = g.circumference_m;
  if (g.WrapsColumns()) return IntegrateOverRect(patch, -0.5 * turn, 0.5 * turn, y0, y1);
  PatchMoments m;
  const double x0 = -half - g.WrapX(x_m);  // sensor start, relative to the centre
  for (int k = -2; k <= 2; ++k) {
    const double lo = std::max(x0 + k * turn, -0.5 * turn);
    const double hi = std::min(x0 + k * turn + g.cols * g.pitch_m, 0.5 * turn);
    if (hi > lo) m += IntegrateOverRect(patch, lo, hi, y0, y1);
  }
  return m;
}

}  // namespace vtp
