#include "stages/marker/marker_corner_refiner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace vtp {

namespace {

/// A side's plateau noise (RMS grey levels, as a fraction of its contrast) up to which its
/// edge points are the equal-area positions; from there to twice it they blend into the
/// half-way crossings (sensor noise sigma 2 on a 195-level edge reads ~0.006, sigma 10
/// ~0.03).
constexpr float kMaxAreaNoise = 0.01f;

/// Bilinear grey level at (x, y), OpenCV pixel convention; the caller keeps it inside.
float Sample(const cv::Mat& gray, float x, float y) {
  const int x0 = static_cast<int>(std::floor(x));
  const int y0 = static_cast<int>(std::floor(y));
  const float fx = x - static_cast<float>(x0);
  const float fy = y - static_cast<float>(y0);
  const std::uint8_t* r0 = gray.ptr<std::uint8_t>(y0) + x0;
  const std::uint8_t* r1 = gray.ptr<std::uint8_t>(y0 + 1) + x0;
  return (1 - fy) * ((1 - fx) * r0[0] + fx * r0[1]) + fy * ((1 - fx) * r1[0] + fx * r1[1]);
}

double SideLength(const std::array<cv::Point2f, 4>& c) {
  double sum = 0;
  for (int k = 0; k < 4; ++k) sum += cv::norm(c[static_cast<std::size_t>(k)] - c[(k + 1) % 4]);
  return sum / 4;
}

/// Edge points of the side a→b: along the outward normal, where the profile crosses
/// halfway between the black inside and the white outside.
void EdgePoints(const cv::Mat& gray, cv::Point2f a, cv::Point2f b, cv::Point2f centre, float reach,
                double min_contrast, std::vector<cv::Point2f>& out) {
  out.clear();
  const cv::Point2f d = b - a;
  const float length = std::hypot(d.x, d.y);
  if (length < 4) return;
  const cv::Point2f u = d / length;
  cv::Point2f n(-u.y, u.x);
  if (n.dot(centre - a) > 0) n = -n;  // outward
  const float step = 0.25f;
  const int half = static_cast<int>(std::ceil(reach / step));
  float profile[64];
  const int count = std::min(2 * half + 1, 64);
  const float t0 = -step * static_cast<float>((count - 1) / 2);
  const int samples = std::clamp(static_cast<int>(length / 1.5f), 6, 64);
  // Equal-area edges (below) need plateaus beside a window of +-1 px: cells of 3.6 px or
  // more (reach 2.5 px); on smaller tags the crossing alone.
  const int area_window = reach >= 2.5f ? static_cast<int>(1.0f / step) : 0;
  struct Crossing {
    cv::Point2f point;
    float at_half = 0, by_area = 0;  ///< the edge along n from point, by either rule
  };
  std::array<Crossing, 64> crossings;
  int found = 0, noise_samples = 0;
  float noise2 = 0, contrast = 0;
  const float lo_x = 1, lo_y = 1;
  const auto hi_x = static_cast<float>(gray.cols - 2), hi_y = static_cast<float>(gray.rows - 2);
  for (int s = 0; s < samples; ++s) {
    const float f = 0.12f + 0.76f * (static_cast<float>(s) + 0.5f) / static_cast<float>(samples);
    const cv::Point2f p = a + d * f;
    const cv::Point2f first = p + n * t0, last = p - n * t0;
    if (std::min(first.x, last.x) < lo_x || std::min(first.y, last.y) < lo_y ||
        std::max(first.x, last.x) > hi_x || std::max(first.y, last.y) > hi_y)
      continue;
    for (int i = 0; i < count; ++i) {
      const cv::Point2f q = p + n * (t0 + step * static_cast<float>(i));
      profile[i] = Sample(gray, q.x, q.y);
    }
    const int quarter = std::max(1, count / 4);
    float inside = 0, outside = 0;
    for (int i = 0; i < quarter; ++i) {
      inside += profile[i];
      outside += profile[count - 1 - i];
    }
    inside /= static_cast<float>(quarter);
    outside /= static_cast<float>(quarter);
    if (outside - inside < min_contrast) continue;
    const float mid = 0.5f * (inside + outside);
    // The crossing nearest the current edge estimate (t = 0).
    float best_t = 1e9f;
    for (int i = 0; i + 1 < count; ++i) {
      if ((profile[i] < mid) == (profile[i + 1] < mid)) continue;
      const float w = (mid - profile[i]) / (profile[i + 1] - profile[i]);
      const float t = t0 + step * (static_cast<float>(i) + w);
      if (std::abs(t) < std::abs(best_t)) best_t = t;
    }
    if (best_t > 1e8f) continue;
    Crossing& c = crossings[found++];
    c.point = p;
    c.at_half = best_t;
    c.by_area = best_t;
    if (area_window > 0) {
      const int centre_i = static_cast<int>(std::lround((best_t - t0) / step));
      const int lo = std::max(0, centre_i - area_window);
      const int hi = std::min(count - 1, centre_i + area_window);
      float area = 0;
      for (int i = lo; i < hi; ++i) area += 0.5f * (profile[i] + profile[i + 1]) - inside;
      const float by_area = t0 + step * static_cast<float>(hi) - step * area / (outside - inside);
      if (std::abs(by_area - best_t) < 1.0f) c.by_area = by_area;
    }
    for (int i = 0; i < quarter; ++i) {
      noise2 += (profile[i] - inside) * (profile[i] - inside) +
                (profile[count - 1 - i] - outside) * (profile[count - 1 - i] - outside);
    }
    noise_samples += 2 * quarter;
    contrast += outside - inside;
  }
  if (found == 0) return;
  // Equal areas: the edge is where a sharp step from `inside` to `outside` would hold the
  // profile's area over +-1 px about the crossing. The half-way crossing reads the edge
  // from two interpolated samples, whose error follows the edge's sub-pixel phase (~0.05
  // px, the same all along a side that runs near a pixel row or column); the pixel's box
  // filter and a symmetric blur preserve a step's area, whatever the phase. But the area
  // sums the noise of its window, where the crossing reads it through the edge's slope:
  // the side's plateau noise relative to its contrast blends from the area (quiet) to the
  // crossing (noisy), smoothly, so that noise never switches a side between the two.
  const float relative_noise = std::sqrt(noise2 / static_cast<float>(std::max(noise_samples, 1))) /
                               (contrast / static_cast<float>(found));
  const float w = std::clamp(2.0f - relative_noise / kMaxAreaNoise, 0.0f, 1.0f);
  for (int i = 0; i < found; ++i) {
    const Crossing& c = crossings[i];
    out.push_back(c.point + n * (c.at_half + w * (c.by_area - c.at_half)));
  }
}

bool Intersect(const cv::Vec4f& l1, const cv::Vec4f& l2, cv::Point2f& out) {
  const double d1x = l1[0], d1y = l1[1], d2x = l2[0], d2y = l2[1];
  const double det = d1x * (-d2y) - d1y * (-d2x);
  if (std::abs(det) < 1e-6) return false;
  const double rx = l2[2] - l1[2], ry = l2[3] - l1[3];
  const double a = (rx * (-d2y) - ry * (-d2x)) / det;
  out = cv::Point2f(static_cast<float>(l1[2] + a * d1x), static_cast<float>(l1[3] + a * d1y));
  return true;
}

bool RefineByEdges(const cv::Mat& gray, int cells_across, const CornerRefinerOptions& options,
                   const RefinerCamera* camera, std::array<cv::Point2f, 4>& corners) {
  const double cell_px = SideLength(corners) / std::max(cells_across, 1);
  const float reach = static_cast<float>(std::clamp(0.7 * cell_px, 1.5, 4.0));
  const bool undistort =
      camera != nullptr && !camera->distortion.empty() && cv::countNonZero(camera->distortion) > 0;
  cv::Point2f centre(0, 0);
  for (const cv::Point2f& c : corners) centre += c * 0.25f;
  std::array<cv::Vec4f, 4> lines;
  std::vector<cv::Point2f> points, normalized;
  for (int k = 0; k < 4; ++k) {
    EdgePoints(gray, corners[static_cast<std::size_t>(k)], corners[(k + 1) % 4], centre, reach,
               options.min_contrast, points);
    if (points.size() < 4) return false;
    if (undistort) {
      cv::undistortPoints(points, normalized, camera->camera_matrix, camera->distortion);
      cv::fitLine(normalized, lines[static_cast<std::size_t>(k)], cv::DIST_HUBER, 0, 1e-7, 1e-4);
    } else {
      cv::fitLine(points, lines[static_cast<std::size_t>(k)], cv::DIST_HUBER, 0, 1e-3, 1e-4);
    }
  }
  std::array<cv::Point2f, 4> refined;
  // Corner k joins side k-1 (from corner k-1) and side k (to corner k+1).
  for (int k = 0; k < 4; ++k) {
    if (!Intersect(lines[(k + 3) % 4], lines[static_cast<std::size_t>(k)],
                   refined[static_cast<std::size_t>(k)]))
      return false;
  }
  if (undistort) {
    std::vector<cv::Point3f> rays;
    for (const cv::Point2f& p : refined) rays.emplace_back(p.x, p.y, 1.0f);
    std::vector<cv::Point2f> pixels;
    cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), camera->camera_matrix,
                      camera->distortion, pixels);
    std::copy(pixels.begin(), pixels.end(), refined.begin());
  }
  // A refinement that moved a corner by more than a cell went wrong: keep the input.
  for (int k = 0; k < 4; ++k) {
    if (cv::norm(refined[static_cast<std::size_t>(k)] - corners[static_cast<std::size_t>(k)]) >
        std::max(1.5, cell_px))
      return false;
  }
  corners = refined;
  return true;
}

}  // namespace

bool RefineMarkerCorners(const cv::Mat& gray, int cells_across, const CornerRefinerOptions& options,
                         const RefinerCamera* camera, std::array<cv::Point2f, 4>& corners) {
  switch (options.method) {
    case CornerRefinement::kNone:
      return true;
    case CornerRefinement::kSubpix: {
      const double cell_px = SideLength(corners) / std::max(cells_across, 1);
      const int half =
          std::max(1, static_cast<int>(std::lround(options.subpix_window_cells * cell_px)));
      std::vector<cv::Point2f> points(corners.begin(), corners.end());
      cv::cornerSubPix(
          gray, points, cv::Size(half, half), cv::Size(-1, -1),
          cv::TermCriteria(cv::TermCriteria::MAX_ITER | cv::TermCriteria::EPS, 30, 0.01));
      std::copy(points.begin(), points.end(), corners.begin());
      return true;
    }
    case CornerRefinement::kEdges: {
      // Twice: the second pass starts from corners already within a fraction of a pixel.
      if (!RefineByEdges(gray, cells_across, options, camera, corners)) return false;
      RefineByEdges(gray, cells_across, options, camera, corners);
      return true;
    }
  }
  return false;
}

}  // namespace vtp
