#include "stages/tactile/contact_blob.h"

#include <algorithm>
#include <cmath>

#include "pipeline/check.h"

namespace vtp {

void AddHertzBlob(const HertzBlob& blob, int rows, int cols, double pitch_m,
                  std::span<float> values, int subsamples) {
  VTP_CHECK(rows >= 1 && cols >= 1 && pitch_m > 0 && subsamples >= 1);
  VTP_CHECK(values.size() >= static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols));
  if (!(blob.force_n > 0 && blob.a_m > 0 && blob.b_m > 0)) return;
  const double p0 = 3 * blob.force_n / (2 * M_PI * blob.a_m * blob.b_m);
  const double cs = std::cos(blob.angle_rad);
  const double sn = std::sin(blob.angle_rad);
  // Half extents of the ellipse's bounding box.
  const double ex = std::hypot(blob.a_m * cs, blob.b_m * sn);
  const double ey = std::hypot(blob.a_m * sn, blob.b_m * cs);
  const int c0 = std::max(0, static_cast<int>(std::floor((blob.x_m - ex) / pitch_m - 0.5)));
  const int c1 = std::min(cols - 1, static_cast<int>(std::ceil((blob.x_m + ex) / pitch_m + 0.5)));
  const int r0 = std::max(0, static_cast<int>(std::floor((blob.y_m - ey) / pitch_m - 0.5)));
  const int r1 = std::min(rows - 1, static_cast<int>(std::ceil((blob.y_m + ey) / pitch_m + 0.5)));
  const double step = pitch_m / subsamples;
  const double inv_a2 = 1 / (blob.a_m * blob.a_m);
  const double inv_b2 = 1 / (blob.b_m * blob.b_m);
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      double sum = 0;
      for (int i = 0; i < subsamples; ++i) {
        const double dy = (r - 0.5) * pitch_m + (i + 0.5) * step - blob.y_m;
        for (int j = 0; j < subsamples; ++j) {
          const double dx = (c - 0.5) * pitch_m + (j + 0.5) * step - blob.x_m;
          const double u = cs * dx + sn * dy;
          const double v = -sn * dx + cs * dy;
          const double q = 1 - u * u * inv_a2 - v * v * inv_b2;
          if (q > 0) sum += std::sqrt(q);
        }
      }
      values[static_cast<std::size_t>(r * cols + c)] +=
          static_cast<float>(p0 * sum / (subsamples * subsamples));
    }
  }
}

}  // namespace vtp
