#pragma once
/// @file
/// Warp models of the SSD tracker (WarpKind) as 3 × 3 matrices, their incremental
/// parameterization for inverse-compositional Gauss–Newton (Baker & Matthews 2004, §3)
/// and the parameters TrackedPatches publishes.
///
/// Internally a warp is a matrix H_c that maps *centred* template coordinates
/// (x − c, c the template centre ((w − 1)/2, (h − 1)/2)) to image pixels; centring
/// decouples rotation and scale from translation and conditions the Hessian. The published
/// form maps template coordinates with their origin at the template's top-left pixel:
/// H_tl = H_c · T(−c). Published parameters (TrackedPatches::Patch::parameters):
///  - kTranslation: tx, ty — W(x) = x + t (t: where template pixel (0, 0) lands)
///  - kSimilarity:  tx, ty, angle_rad, scale — W(x) = scale · R(angle) · x + t
///  - kAffine:      a11, a12, tx, a21, a22, ty — the 2 × 3 matrix, row-major
///  - kHomography:  h11, h12, h13, h21, h22, h23, h31, h32 (h33 = 1), row-major

#include <array>
#include <optional>
#include <string_view>

#include <Eigen/Core>

#include "stages/vision/vision_types.h"

namespace vtp::ssd {

/// Number of warp parameters: 2, 4, 6 or 8.
constexpr int ParameterCount(WarpKind kind) {
  switch (kind) {
    case WarpKind::kTranslation:
      return 2;
    case WarpKind::kSimilarity:
      return 4;
    case WarpKind::kAffine:
      return 6;
    case WarpKind::kHomography:
      return 8;
  }
  return 2;
}

/// "translation", "similarity", "affine", "homography".
std::string_view WarpKindName(WarpKind kind);
/// The inverse of WarpKindName (also accepts "rst" for similarity); nullopt if unknown.
std::optional<WarpKind> ParseWarpKind(std::string_view name);

/// The incremental warp M(Δp) about the identity, in centred template coordinates:
///  - translation (tx, ty);  similarity (a, b, tx, ty): [[1+a, −b, tx], [b, 1+a, ty]];
///  - affine (p1..p6): [[1+p1, p3, p5], [p2, 1+p4, p6]];
///  - homography (p1..p8): the affine rows and [p7, p8, 1].
Eigen::Matrix3d IncrementMatrix(WarpKind kind, const double* dp);

/// ∂W/∂p at Δp = 0 for the point (x, y): the x and y rows, ParameterCount(kind) each.
void WarpJacobian(WarpKind kind, double x, double y, double* jx, double* jy);

/// Published parameters of a top-left-origin matrix (see the file comment).
std::array<double, 8> ParametersFromMatrix(WarpKind kind, const Eigen::Matrix3d& H_tl);
/// The inverse of ParametersFromMatrix.
Eigen::Matrix3d MatrixFromParameters(WarpKind kind, const std::array<double, 8>& parameters);

/// Applies a 3 × 3 warp to a point (projective division included).
inline Eigen::Vector2d ApplyWarp(const Eigen::Matrix3d& H, const Eigen::Vector2d& x) {
  const Eigen::Vector3d u = H * x.homogeneous();
  return u.head<2>() / u.z();
}

/// Translation matrix T(t).
inline Eigen::Matrix3d TranslationMatrix(double tx, double ty) {
  Eigen::Matrix3d t = Eigen::Matrix3d::Identity();
  t(0, 2) = tx;
  t(1, 2) = ty;
  return t;
}

}  // namespace vtp::ssd
