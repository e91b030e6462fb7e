#include "stages/plant/prism_contact.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "stages/tactile/axis_angle.h"

namespace vtp {
namespace {

/// The four side-face directions d and their in-face perpendiculars e (in O).
struct FaceAxes {
  Eigen::Vector3d d, e;
};
const std::array<FaceAxes, 4>& Faces() {
  static const std::array<FaceAxes, 4> faces = {
      {{Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()},
       {-Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()},
       {Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX()},
       {-Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX()}}};
  return faces;
}

}  // namespace

double PrismShape::HalfWidthAt(double s_m) const {
  return half_width_m - s_m * std::tan(taper_rad);
}

double PrismShape::VolumeM3() const {
  // ∫ (2 w(s))² ds over [−H/2, H/2] = 4 (w0² H + tan²θ H³ / 12).
  const double t = std::tan(taper_rad);
  return 4 * (half_width_m * half_width_m * height_m + t * t * height_m * height_m * height_m / 12);
}

double PrismShape::LowestZ(const Eigen::Isometry3d& X_WO) const {
  double lowest = std::numeric_limits<double>::infinity();
  for (const double s : {-0.5 * height_m, 0.5 * height_m}) {
    const double w = HalfWidthAt(s);
    for (const double u : {-w, w}) {
      for (const double v : {-w, w}) {
        lowest = std::min(lowest, (X_WO * Eigen::Vector3d(u, v, s)).z());
      }
    }
  }
  return lowest;
}

PrismFaceContact FaceContactOnPad(const PrismShape& prism, const Eigen::Isometry3d& X_SO, int rows,
                                  int cols, double pitch_m, double stiffness_pa_m) {
  PrismFaceContact out;
  const Eigen::Matrix3d& R_SO = X_SO.linear();
  const double t = std::tan(prism.taper_rad);
  const double norm = std::sqrt(1 + t * t);
  const Eigen::Vector3d z_O = Eigen::Vector3d::UnitZ();
  // The face facing the pad: its outward normal most along −z_S.
  int best = -1;
  Eigen::Vector3d n_S = Eigen::Vector3d::Zero();
  double best_nz = -0.2;  // within ~78° of facing the pad
  for (int f = 0; f < 4; ++f) {
    const Eigen::Vector3d n_f_S = R_SO * ((Faces()[f].d + t * z_O) / norm);
    if (n_f_S.z() < best_nz) {
      best_nz = n_f_S.z();
      best = f;
      n_S = n_f_S;
    }
  }
  if (best < 0) return out;
  const FaceAxes& face = Faces()[best];
  // Plane of the face in S: n_S · X = delta_S (it is (d + t z)·P = w0 in O).
  const double delta_S = prism.half_width_m / norm + n_S.dot(X_SO.translation());
  // pen(x, y) = −z_face(x, y) = (n.x·x + n.y·y − delta_S) / n.z, in S's x, y.
  const double x0 = 0.5 * (cols - 1) * pitch_m, y0 = 0.5 * (rows - 1) * pitch_m;
  LinearField pen;
  pen.cx = n_S.x() / n_S.z();
  pen.cy = n_S.y() / n_S.z();
  pen.c0 = -delta_S / n_S.z() - pen.cx * x0 - pen.cy * y0;  // in surface coordinates
  // The face's trapezoid, projected on the pad, in surface coordinates.
  const double s0 = -0.5 * prism.height_m, s1 = 0.5 * prism.height_m;
  const double w0 = prism.HalfWidthAt(s0), w1 = prism.HalfWidthAt(s1);
  const Eigen::Vector3d corners_O[4] = {
      s0 * z_O + w0 * (face.d - face.e), s0 * z_O + w0 * (face.d + face.e),
      s1 * z_O + w1 * (face.d + face.e), s1 * z_O + w1 * (face.d - face.e)};
  for (const Eigen::Vector3d& c : corners_O) {
    const Eigen::Vector3d p = X_SO * c;
    out.region.Add(Eigen::Vector2d(p.x() + x0, p.y() + y0));
  }
  out.region.ClipBox(-0.5 * pitch_m, (cols - 0.5) * pitch_m, -0.5 * pitch_m,
                     (rows - 0.5) * pitch_m);
  out.region.ClipHalfPlane(pen.cx, pen.cy, pen.c0);
  if (out.region.empty()) return out;
  out.pressure = {stiffness_pa_m * pen.c0, stiffness_pa_m * pen.cx, stiffness_pa_m * pen.cy};
  const PatchMoments m = IntegrateLinear(out.region, out.pressure);
  if (!(m.force_n > 0)) return out;
  out.in_contact = true;
  out.force_n = m.force_n;
  out.centroid_m = Eigen::Vector2d(m.first_moment_x_n_m, m.first_moment_y_n_m) / m.force_n;
  out.area_m2 = m.area_m2;
  const Eigen::Vector3d a = R_SO.col(2);
  out.orientation_rad = FoldAxis(std::atan2(a.y(), a.x()));
  const Eigen::Vector2d along = Eigen::Vector2d(a.x(), a.y()).normalized();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int i = 0; i < out.region.count; ++i) {
    const Eigen::Vector2d& q = out.region.v[static_cast<std::size_t>(i)];
    out.max_penetration_m = std::max(out.max_penetration_m, pen.At(q));
    if (along.allFinite()) {
      lo = std::min(lo, along.dot(q));
      hi = std::max(hi, along.dot(q));
    }
  }
  out.length_m = along.allFinite() ? hi - lo : 0;
  return out;
}

}  // namespace vtp
