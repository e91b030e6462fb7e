#include "stages/tactile/contact_shape_fit.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "stages/tactile/axis_angle.h"

namespace vtp {

namespace {

constexpr int kParams = 6;  // x, y, θ, ln a, ln b, p0
constexpr double kPi = std::numbers::pi;
constexpr int kMaxIterations = 20;
using Vector = Eigen::Matrix<double, kParams, 1>;
using Matrix = Eigen::Matrix<double, kParams, kParams>;

/// The window in fit coordinates: transposed (x ↔ y) when the contact lies nearer the
/// rows' direction, so the exact integral always runs across the contact.
struct FitGrid {
  int row0 = 0, col0 = 0, rows = 0, cols = 0;
  int used = 0;  // taxels with use set
  std::array<double, kMaxWindowTaxels> data{};
  std::array<bool, kMaxWindowTaxels> use{};
};

struct Evaluation {
  std::array<double, kMaxWindowTaxels> model{};
  std::array<std::array<double, kParams>, kMaxWindowTaxels> jacobian{};
};

Vector ToVector(const HertzEllipse& e) {
  Vector v;
  v << e.x, e.y, e.angle_rad, std::log(e.a), std::log(e.b), e.peak_pa;
  return v;
}

HertzEllipse FromVector(const Vector& v) {
  return {v[0], v[1], v[2], std::exp(v[3]), std::exp(v[4]), v[5]};
}

/// The value H(t) = ∫₀ᵗ sqrt(R² − s²) ds (clipped to |t| ≤ R), its t-derivative
/// sqrt(R² − t²) and asin(t/R) = 2·∂H/∂R², at a row boundary.
struct Boundary {
  double h = 0, root = 0, arc = 0;
};

Boundary AtBoundary(double t, double r, double r2) {
  if (t <= -r) return {-0.25 * kPi * r2, 0, -0.5 * kPi};
  if (t >= r) return {0.25 * kPi * r2, 0, 0.5 * kPi};
  const double root = std::sqrt(r2 - t * t);
  const double arc = std::asin(t / r);
  return {0.5 * (t * root + r2 * arc), root, arc};
}

/// Model (mean pressure per taxel) and, if `jacobian`, its derivatives by the parameters,
/// for every taxel of a rows × cols window at (row0, col0), exact along y.
void Evaluate(const Vector& q, int row0, int col0, int rows, int cols, Evaluation& out,
              bool jacobian) {
  const int n = rows * cols;
  std::fill_n(out.model.begin(), n, 0.0);
  if (jacobian) std::fill_n(out.jacobian.begin(), n, std::array<double, kParams>{});
  const double x0 = q[0], y0 = q[1], c = std::cos(q[2]), s = std::sin(q[2]);
  const double ia = std::exp(-2 * q[3]), ib = std::exp(-2 * q[4]), p0 = q[5];
  const double a_ = s * s * ia + c * c * ib;  // q(y) = A·(y − yc)² + β along a line x = const
  const double b_ = c * s * (ia - ib);
  const double d_ = ia * ib;
  // ∂(A, B, D) by θ, ln a, ln b.
  const double da[3] = {2 * b_, -2 * ia * s * s, -2 * ib * c * c};
  const double db[3] = {(c * c - s * s) * (ia - ib), -2 * ia * c * s, 2 * ib * c * s};
  const double dd[3] = {0, -2 * d_, -2 * d_};
  const double sa = std::sqrt(a_);
  const double weight = 1.0 / kLinesPerTaxel;
  std::array<Boundary, kMaxWindowTaxels + 1> bound;
  for (int col = 0; col < cols; ++col) {
    for (int k = 0; k < kLinesPerTaxel; ++k) {
      const double dx = col0 + col - 0.5 + (k + 0.5) * weight - x0;
      const double r2 = 1 / a_ - d_ * dx * dx / (a_ * a_);
      if (!(r2 > 0)) continue;
      const double r = std::sqrt(r2);
      const double yc = y0 - dx * b_ / a_;
      for (int j = 0; j <= rows; ++j) {
        bound[static_cast<std::size_t>(j)] = AtBoundary(row0 + j - 0.5 - yc, r, r2);
      }
      // ∂yc, ∂R², ∂sqrt(A) for x, y, θ, ln a, ln b.
      double dyc[5], dr2[5], dsa[5];
      dyc[0] = b_ / a_, dr2[0] = 2 * d_ * dx / (a_ * a_), dsa[0] = 0;
      dyc[1] = 1, dr2[1] = 0, dsa[1] = 0;
      for (int p = 0; p < 3; ++p) {
        dyc[p + 2] = -dx * (db[p] * a_ - b_ * da[p]) / (a_ * a_);
        dr2[p + 2] =
            -da[p] / (a_ * a_) - dx * dx * (dd[p] / (a_ * a_) - 2 * d_ * da[p] / (a_ * a_ * a_));
        dsa[p + 2] = da[p] / (2 * sa);
      }
      for (int row = 0; row < rows; ++row) {
        const Boundary& lo = bound[static_cast<std::size_t>(row)];
        const Boundary& hi = bound[static_cast<std::size_t>(row) + 1];
        const double dh = hi.h - lo.h;
        if (dh == 0) continue;
        const auto i = static_cast<std::size_t>(row * cols + col);
        out.model[i] += weight * p0 * sa * dh;
        if (!jacobian) continue;
        const double droot = hi.root - lo.root, darc = hi.arc - lo.arc;
        auto& g = out.jacobian[i];
        for (int p = 0; p < 5; ++p) {
          const double dp = dsa[p] * dh + sa * (-dyc[p] * droot + 0.5 * dr2[p] * darc);
          g[static_cast<std::size_t>(p)] += weight * p0 * dp;
        }
        g[5] += weight * sa * dh;
      }
    }
  }
}

double Cost(const FitGrid& g, const Evaluation& e) {
  double sum = 0;
  for (int i = 0; i < g.rows * g.cols; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!g.use[k]) continue;
    const double r = e.model[k] - g.data[k];
    sum += r * r;
  }
  return sum;
}

bool Plausible(const Vector& q, const Vector& start) {
  return q.allFinite() && std::hypot(q[0] - start[0], q[1] - start[1]) <= 1.5 && q[3] > -3.5 &&
         q[4] > -3.5 && q[3] < 4.2 && q[4] < 4.2 && q[5] > 0;
}

/// JᵀJ and Jᵀr over the used taxels.
void NormalEquations(const FitGrid& g, const Evaluation& e, Matrix& jtj, Vector& jtr) {
  jtj.setZero();
  jtr.setZero();
  for (int i = 0; i < g.rows * g.cols; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!g.use[k]) continue;
    const Eigen::Map<const Vector> row(e.jacobian[k].data());
    jtj.selfadjointView<Eigen::Lower>().rankUpdate(row);
    jtr += row * (e.model[k] - g.data[k]);
  }
  jtj = jtj.selfadjointView<Eigen::Lower>();
}

/// sqrt((JᵀJ)⁻¹_θθ), infinite when JᵀJ is singular to working precision (judged on
/// JᵀJ scaled to a unit diagonal: the parameters' units differ by orders of magnitude).
double AngleSensitivity(const Matrix& jtj) {
  const Vector d = jtj.diagonal();
  if (!((d.array() > 0).all())) return std::numeric_limits<double>::infinity();
  const Vector inv_sqrt = d.cwiseSqrt().cwiseInverse();
  const Matrix scaled = inv_sqrt.asDiagonal() * jtj * inv_sqrt.asDiagonal();
  const Eigen::FullPivLU<Matrix> lu(scaled);
  if (lu.rank() < kParams) return std::numeric_limits<double>::infinity();
  const double v = lu.inverse()(2, 2) * inv_sqrt[2] * inv_sqrt[2];
  return v > 0 ? std::sqrt(v) : std::numeric_limits<double>::infinity();
}

/// Levenberg–Marquardt (Marquardt's diagonal scaling) on the grid's used taxels.
HertzFitResult Solve(const FitGrid& g, const Vector& start, bool fix_angle) {
  HertzFitResult out;
  // The current point's evaluation and a trial step's, swapped by pointer on acceptance.
  Evaluation evaluations[2];
  Evaluation* e = &evaluations[0];
  Evaluation* trial = &evaluations[1];
  Vector q = start;
  Evaluate(q, g.row0, g.col0, g.rows, g.cols, *e, true);
  double cost = Cost(g, *e);
  out.rms_start_pa = std::sqrt(cost / g.used);
  double lambda = 1e-3;
  Matrix jtj;
  Vector jtr;
  for (int it = 0; it < kMaxIterations; ++it) {
    NormalEquations(g, *e, jtj, jtr);
    if (fix_angle) {
      jtj.row(2).setZero();
      jtj.col(2).setZero();
      jtj(2, 2) = 1;
      jtr[2] = 0;
    }
    bool accepted = false;
    const double before = cost;
    Vector step = Vector::Zero();
    for (int tries = 0; tries < 12 && !accepted; ++tries) {
      Matrix damped = jtj;
      for (int p = 0; p < kParams; ++p) damped(p, p) += lambda * std::max(jtj(p, p), 1e-12);
      step = -damped.ldlt().solve(jtr);
      const Vector next = q + step;
      if (!Plausible(next, start)) {
        lambda *= 4;
        continue;
      }
      Evaluate(next, g.row0, g.col0, g.rows, g.cols, *trial, true);
      const double next_cost = Cost(g, *trial);
      if (next_cost <= cost) {
        accepted = true;
        q = next;
        cost = next_cost;
        std::swap(e, trial);  // the pointers
        lambda = std::max(lambda / 3, 1e-9);
      } else {
        lambda *= 4;
      }
    }
    out.iterations = it + 1;
    if (!accepted) break;  // no step lowers the cost: a minimum (or a flat valley)
    // Converged when a step moves the centre by < 1e-4 taxel and the angle by < 1e-5 rad,
    // or lowers the cost by < 1e-6 of itself (noise: the last steps only crawl).
    const bool small = std::fabs(step[0]) < 1e-4 && std::fabs(step[1]) < 1e-4 &&
                       std::fabs(step[2]) < 1e-5 && std::fabs(step[3]) < 1e-4 &&
                       std::fabs(step[4]) < 1e-4;
    if (small || before - cost < 1e-6 * before) break;
  }
  NormalEquations(g, *e, jtj, jtr);
  out.angle_rad_per_pa = AngleSensitivity(jtj);
  out.rms_pa = std::sqrt(cost / g.used);
  out.ok = Plausible(q, start);
  out.ellipse = FromVector(q);
  return out;
}

/// θ into (−π/2, π/2], a ≥ b.
HertzEllipse Normalized(HertzEllipse e) {
  if (e.b > e.a) {
    std::swap(e.a, e.b);
    e.angle_rad += 0.5 * kPi;
  }
  e.angle_rad = FoldAxis(e.angle_rad);
  return e;
}

/// The same ellipse with x and y swapped (the grid mirrored about its diagonal).
HertzEllipse Transposed(HertzEllipse e) {
  std::swap(e.x, e.y);
  e.angle_rad = 0.5 * kPi - e.angle_rad;
  return e;
}

}  // namespace

HertzEllipse HertzStartFromMoments(const ContactSegment& segment) {
  // The marginal of the Hertz ellipse along an axis is a parabola: variance a²/5; the
  // taxel's box adds 1/12.
  constexpr double kBox = 1.0 / 12;
  const double a = std::sqrt(5 * std::max(segment.major_moment() - kBox, 0.01));
  const double b = std::max(std::sqrt(5 * std::max(segment.minor_moment() - kBox, 0.0)), 0.5);
  HertzEllipse e;
  e.x = segment.x;
  e.y = segment.y;
  e.angle_rad = segment.major_axis_rad();
  e.a = std::max(a, b);
  e.b = b;
  e.peak_pa = 3 * segment.sum_pa / (2 * kPi * e.a * e.b);
  return e;
}

HertzFitResult FitHertzEllipse(const ShapeFitWindow& w, const HertzEllipse& start,
                               const HertzFitOptions& options) {
  const int n = w.rows * w.cols;
  if (w.rows < 1 || w.cols < 1 || n > kMaxWindowTaxels || w.row0 < 0 || w.col0 < 0 ||
      w.row0 + w.rows > w.grid.rows || w.col0 + w.cols > w.grid.cols ||
      w.grid.values.size() < static_cast<std::size_t>(w.grid.rows * w.grid.cols) ||
      w.use.size() < static_cast<std::size_t>(n)) {
    return {};
  }
  HertzEllipse s = Normalized(start);
  if (!ToVector(s).allFinite() || !(s.a > 0) || !(s.b > 0) || !(s.peak_pa > 0)) return {};
  const bool transpose = std::fabs(s.angle_rad) > 0.25 * kPi;
  FitGrid g;
  g.row0 = transpose ? w.col0 : w.row0;
  g.col0 = transpose ? w.row0 : w.col0;
  g.rows = transpose ? w.cols : w.rows;
  g.cols = transpose ? w.rows : w.cols;
  for (int r = 0; r < w.rows; ++r) {
    for (int c = 0; c < w.cols; ++c) {
      const auto to = static_cast<std::size_t>(transpose ? c * w.rows + r : r * w.cols + c);
      const float value = w.grid.at(w.row0 + r, w.col0 + c);
      g.data[to] = value;
      g.use[to] = w.use[static_cast<std::size_t>(r * w.cols + c)] != 0 && std::isfinite(value);
      g.used += g.use[to];
    }
  }
  if (g.used < 4) return {};
  if (transpose) s = Transposed(s);
  HertzFitResult out = Solve(g, ToVector(s), options.fix_angle);
  if (transpose) out.ellipse = Transposed(out.ellipse);
  out.ellipse = Normalized(out.ellipse);
  return out;
}

void RenderHertzEllipse(const HertzEllipse& e, int row0, int col0, int rows, int cols,
                        std::span<double> out) {
  if (rows < 1 || cols < 1 || rows * cols > kMaxWindowTaxels ||
      out.size() < static_cast<std::size_t>(rows * cols)) {
    return;
  }
  HertzEllipse s = Normalized(e);
  const bool transpose = std::fabs(s.angle_rad) > 0.25 * kPi;
  if (transpose) s = Transposed(s);
  Evaluation ev;
  Evaluate(ToVector(s), transpose ? col0 : row0, transpose ? row0 : col0, transpose ? cols : rows,
           transpose ? rows : cols, ev, false);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      out[static_cast<std::size_t>(r * cols + c)] =
          ev.model[static_cast<std::size_t>(transpose ? c * rows + r : r * cols + c)];
    }
  }
}

}  // namespace vtp
