#include "stages/ssd/ssd_template.h"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "stages/ssd/ssd_warp.h"

namespace vtp::ssd {

bool BuildTemplateLevel(WarpKind kind, const float* bordered, int width, int height, bool normalize,
                        SsdTemplateLevel& out) {
  const int np = ParameterCount(kind);
  const int n = width * height;
  const int bw = width + 2;
  out.width = width;
  out.height = height;
  out.kind = kind;
  out.parameter_count = np;
  out.values.assign(n, 0.0f);
  out.steepest_descent.assign(static_cast<std::size_t>(n) * np, 0.0f);

  double sum = 0;
  double sum_sq = 0;
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      const double v = bordered[(j + 1) * bw + (i + 1)];
      sum += v;
      sum_sq += v * v;
    }
  }
  out.mean = sum / n;
  out.stddev = std::sqrt(std::max(0.0, sum_sq / n - out.mean * out.mean));

  const double cx = 0.5 * (width - 1);
  const double cy = 0.5 * (height - 1);
  Eigen::Matrix<double, 8, 8> hessian = Eigen::Matrix<double, 8, 8>::Zero();
  double gradient_energy = 0;
  double jx[8];
  double jy[8];
  double sd[8];
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      const float* c = bordered + (j + 1) * bw + (i + 1);
      const double gx = 0.5 * (c[1] - c[-1]);
      const double gy = 0.5 * (c[bw] - c[-bw]);
      gradient_energy += gx * gx + gy * gy;
      WarpJacobian(kind, i - cx, j - cy, jx, jy);
      const int k = j * width + i;
      out.values[k] = static_cast<float>(normalize ? *c - out.mean : *c);
      for (int a = 0; a < np; ++a) {
        sd[a] = gx * jx[a] + gy * jy[a];
        out.steepest_descent[static_cast<std::size_t>(a) * n + k] = static_cast<float>(sd[a]);
      }
      for (int a = 0; a < np; ++a) {
        for (int b = 0; b < np; ++b) hessian(a, b) += sd[a] * sd[b];
      }
    }
  }
  if (gradient_energy / n < 1.0) return false;

  const Eigen::MatrixXd h = hessian.topLeftCorner(np, np);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(h);
  const Eigen::VectorXd ev = eig.eigenvalues();
  if (!(ev.minCoeff() > 1e-9 * ev.maxCoeff())) return false;
  out.hessian_inverse.setZero();
  out.hessian_inverse.topLeftCorner(np, np) =
      eig.eigenvectors() * ev.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  return true;
}

}  // namespace vtp::ssd
