#include "stages/ssd/ssd_warp.h"

#include <cmath>

namespace vtp::ssd {

std::string_view WarpKindName(WarpKind kind) {
  switch (kind) {
    case WarpKind::kTranslation:
      return "translation";
    case WarpKind::kSimilarity:
      return "similarity";
    case WarpKind::kAffine:
      return "affine";
    case WarpKind::kHomography:
      return "homography";
  }
  return "translation";
}

std::optional<WarpKind> ParseWarpKind(std::string_view name) {
  if (name == "translation") return WarpKind::kTranslation;
  if (name == "similarity" || name == "rst") return WarpKind::kSimilarity;
  if (name == "affine") return WarpKind::kAffine;
  if (name == "homography") return WarpKind::kHomography;
  return std::nullopt;
}

Eigen::Matrix3d IncrementMatrix(WarpKind kind, const double* dp) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  switch (kind) {
    case WarpKind::kTranslation:
      m(0, 2) = dp[0];
      m(1, 2) = dp[1];
      break;
    case WarpKind::kSimilarity:
      m(0, 0) = 1 + dp[0];
      m(0, 1) = -dp[1];
      m(1, 0) = dp[1];
      m(1, 1) = 1 + dp[0];
      m(0, 2) = dp[2];
      m(1, 2) = dp[3];
      break;
    case WarpKind::kAffine:
    case WarpKind::kHomography:
      m(0, 0) = 1 + dp[0];
      m(1, 0) = dp[1];
      m(0, 1) = dp[2];
      m(1, 1) = 1 + dp[3];
      m(0, 2) = dp[4];
      m(1, 2) = dp[5];
      if (kind == WarpKind::kHomography) {
        m(2, 0) = dp[6];
        m(2, 1) = dp[7];
      }
      break;
  }
  return m;
}

void WarpJacobian(WarpKind kind, double x, double y, double* jx, double* jy) {
  switch (kind) {
    case WarpKind::kTranslation:
      jx[0] = 1, jx[1] = 0;
      jy[0] = 0, jy[1] = 1;
      return;
    case WarpKind::kSimilarity:
      jx[0] = x, jx[1] = -y, jx[2] = 1, jx[3] = 0;
      jy[0] = y, jy[1] = x, jy[2] = 0, jy[3] = 1;
      return;
    case WarpKind::kAffine:
    case WarpKind::kHomography:
      jx[0] = x, jx[1] = 0, jx[2] = y, jx[3] = 0, jx[4] = 1, jx[5] = 0;
      jy[0] = 0, jy[1] = x, jy[2] = 0, jy[3] = y, jy[4] = 0, jy[5] = 1;
      if (kind == WarpKind::kHomography) {
        jx[6] = -x * x, jx[7] = -x * y;
        jy[6] = -x * y, jy[7] = -y * y;
      }
      return;
  }
}

std::array<double, 8> ParametersFromMatrix(WarpKind kind, const Eigen::Matrix3d& H_tl) {
  const Eigen::Matrix3d h = H_tl / H_tl(2, 2);
  std::array<double, 8> p{};
  switch (kind) {
    case WarpKind::kTranslation:
      p[0] = h(0, 2);
      p[1] = h(1, 2);
      break;
    case WarpKind::kSimilarity:
      p[0] = h(0, 2);
      p[1] = h(1, 2);
      p[2] = std::atan2(h(1, 0), h(0, 0));
      p[3] = std::hypot(h(0, 0), h(1, 0));
      break;
    case WarpKind::kAffine:
      p = {h(0, 0), h(0, 1), h(0, 2), h(1, 0), h(1, 1), h(1, 2), 0, 0};
      break;
    case WarpKind::kHomography:
      p = {h(0, 0), h(0, 1), h(0, 2), h(1, 0), h(1, 1), h(1, 2), h(2, 0), h(2, 1)};
      break;
  }
  return p;
}

Eigen::Matrix3d MatrixFromParameters(WarpKind kind, const std::array<double, 8>& p) {
  Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
  switch (kind) {
    case WarpKind::kTranslation:
      h(0, 2) = p[0];
      h(1, 2) = p[1];
      break;
    case WarpKind::kSimilarity: {
      const double c = p[3] * std::cos(p[2]);
      const double s = p[3] * std::sin(p[2]);
      h << c, -s, p[0], s, c, p[1], 0, 0, 1;
      break;
    }
    case WarpKind::kAffine:
      h << p[0], p[1], p[2], p[3], p[4], p[5], 0, 0, 1;
      break;
    case WarpKind::kHomography:
      h << p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], 1;
      break;
  }
  return h;
}

}  // namespace vtp::ssd
