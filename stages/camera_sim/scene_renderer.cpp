#include "stages/camera_sim/scene_renderer.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "pipeline/check.h"

namespace vtp {

namespace {
constexpr double kMinDepthM = 1e-3;
constexpr int kEdgeSamples = 8;  // points per edge for the footprint under distortion
}  // namespace

SceneRenderer::SceneRenderer(const CameraModel& camera, int supersample, float background)
    : camera_(camera),
      supersample_(supersample),
      background_(background),
      distorted_(camera.has_distortion()) {
  VTP_CHECK(supersample >= 1);
  VTP_CHECK(camera.width > 0 && camera.height > 0 && camera.valid());
  // Multi-jittered sample positions (Chiu, Shirley and Wang; shuffled as Kensler does):
  // one sample in each cell of the S × S grid, each on its own row and column of the
  // S² × S² grid, and the fine offsets shuffled (fixed seed) so that no edge direction
  // lines the samples up (the canonical pattern aliases edges of slope 1/S to S levels).
  const int s = supersample;
  std::vector<int> fine_x(static_cast<std::size_t>(s * s)), fine_y(fine_x.size());
  for (int j = 0; j < s; ++j) {
    for (int i = 0; i < s; ++i) {
      fine_x[static_cast<std::size_t>(j * s + i)] = j;
      fine_y[static_cast<std::size_t>(j * s + i)] = i;
    }
  }
  std::mt19937 rng(12345);
  for (int i = 0; i < s; ++i) {  // shuffle fine x among the cells of column i
    for (int j = s - 1; j > 0; --j) {
      const int k = std::uniform_int_distribution<int>(0, j)(rng);
      std::swap(fine_x[static_cast<std::size_t>(j * s + i)],
                fine_x[static_cast<std::size_t>(k * s + i)]);
    }
  }
  for (int j = 0; j < s; ++j) {  // shuffle fine y among the cells of row j
    for (int i = s - 1; i > 0; --i) {
      const int k = std::uniform_int_distribution<int>(0, i)(rng);
      std::swap(fine_y[static_cast<std::size_t>(j * s + i)],
                fine_y[static_cast<std::size_t>(j * s + k)]);
    }
  }
  const double n = s * s;
  for (int j = 0; j < s; ++j) {
    for (int i = 0; i < s; ++i) {
      const std::size_t c = static_cast<std::size_t>(j * s + i);
      sample_dx_.push_back((i * s + fine_x[c] + 0.5) / n - 0.5);
      sample_dy_.push_back((j * s + fine_y[c] + 0.5) / n - 0.5);
    }
  }
  if (distorted_) {
    corner_rays_.create(camera.height + 1, camera.width + 1, CV_64FC2);
    for (int r = 0; r <= camera.height; ++r) {
      auto* row = corner_rays_.ptr<cv::Vec2d>(r);
      for (int c = 0; c <= camera.width; ++c) {
        const Eigen::Vector2d n = camera.PixelToNormalized({c - 0.5, r - 0.5});
        row[c] = {n.x(), n.y()};
      }
    }
  }
}

Eigen::Vector2d SceneRenderer::Normalized(double u, double v) const {
  if (!distorted_) {
    const double y = (v - camera_.cy) / camera_.fy;
    return {(u - camera_.cx - camera_.skew * y) / camera_.fx, y};
  }
  // Bilinear in the pixel-corner grid: grid (i, j) is at (j − 0.5, i − 0.5).
  const double gx = std::clamp(u + 0.5, 0.0, static_cast<double>(camera_.width) - 1e-9);
  const double gy = std::clamp(v + 0.5, 0.0, static_cast<double>(camera_.height) - 1e-9);
  const int j = static_cast<int>(gx), i = static_cast<int>(gy);
  const double fx = gx - j, fy = gy - i;
  const cv::Vec2d* r0 = corner_rays_.ptr<cv::Vec2d>(i);
  const cv::Vec2d* r1 = corner_rays_.ptr<cv::Vec2d>(i + 1);
  const cv::Vec2d top = r0[j] * (1 - fx) + r0[j + 1] * fx;
  const cv::Vec2d bottom = r1[j] * (1 - fx) + r1[j + 1] * fx;
  const cv::Vec2d n = top * (1 - fy) + bottom * fy;
  return {n[0], n[1]};
}

cv::Rect SceneRenderer::Footprint(const ScenePlane& plane, const Eigen::Isometry3d& X_CP) const {
  const double hw = plane.width_m / 2, hh = plane.height_m / 2;
  const Eigen::Vector3d corners[4] = {{-hw, hh, 0}, {hw, hh, 0}, {hw, -hh, 0}, {-hw, -hh, 0}};
  double x0 = 1e18, y0 = 1e18, x1 = -1e18, y1 = -1e18;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d a = corners[k], b = corners[(k + 1) % 4];
    for (int s = 0; s < kEdgeSamples; ++s) {
      const Eigen::Vector3d p_C = X_CP * (a + (b - a) * (static_cast<double>(s) / kEdgeSamples));
      if (p_C.z() < kMinDepthM) return {};
      const Eigen::Vector2d uv = camera_.Project(p_C);
      if (!std::isfinite(uv.x()) || !std::isfinite(uv.y())) return {};
      x0 = std::min(x0, uv.x());
      x1 = std::max(x1, uv.x());
      y0 = std::min(y0, uv.y());
      y1 = std::max(y1, uv.y());
    }
  }
  // Pixels whose square [u − 0.5, u + 0.5) meets the box, plus one pixel of margin for the
  // curvature of edges between samples under distortion.
  const int margin = distorted_ ? 2 : 1;
  const int ix0 = std::max(0, static_cast<int>(std::floor(std::max(x0, -1e6))) - margin);
  const int iy0 = std::max(0, static_cast<int>(std::floor(std::max(y0, -1e6))) - margin);
  const int ix1 =
      std::min(camera_.width, static_cast<int>(std::ceil(std::min(x1, 1e6))) + margin + 1);
  const int iy1 =
      std::min(camera_.height, static_cast<int>(std::ceil(std::min(y1, 1e6))) + margin + 1);
  if (ix1 <= ix0 || iy1 <= iy0) return {};
  return {ix0, iy0, ix1 - ix0, iy1 - iy0};
}

void SceneRenderer::Render(std::span<const ScenePlane> planes,
                           std::span<const Eigen::Isometry3d> X_CP, cv::Mat& out) const {
  VTP_CHECK(planes.size() == X_CP.size());
  out.create(camera_.height, camera_.width, CV_32FC1);
  out.setTo(background_);
  // Painter's order: farthest plane centre first. At most a few planes: no allocation
  // beyond this small index array (kept on the stack for up to 16 planes).
  constexpr std::size_t kMaxPlanes = 16;
  VTP_CHECK(planes.size() <= kMaxPlanes);
  std::size_t order[kMaxPlanes];
  for (std::size_t i = 0; i < planes.size(); ++i) order[i] = i;
  std::sort(order, order + planes.size(), [&](std::size_t a, std::size_t b) {
    return X_CP[a].translation().z() > X_CP[b].translation().z();
  });
  for (std::size_t k = 0; k < planes.size(); ++k) {
    const std::size_t i = order[k];
    if (planes[i].texture.empty()) continue;
    RenderPlane(planes[i], X_CP[i], out);
  }
}

void SceneRenderer::RenderPlane(const ScenePlane& plane, const Eigen::Isometry3d& X_CP,
                                cv::Mat& out) const {
  const cv::Rect box = Footprint(plane, X_CP);
  if (box.empty()) return;
  VTP_CHECK(plane.texture.type() == CV_32FC1);
  const int cols = plane.texture.cols, rows = plane.texture.rows;

  // Plane (a, b, 1) → normalized homogeneous: G = [r1 r2 t]; its inverse takes a ray to
  // (a, b, 1) / depth. Then plane metres → texel coordinates (texel centres at integers).
  Eigen::Matrix3d g;
  g.col(0) = X_CP.linear().col(0);
  g.col(1) = X_CP.linear().col(1);
  g.col(2) = X_CP.translation();
  Eigen::Matrix3d to_texel;
  to_texel << cols / plane.width_m, 0, cols / 2.0 - 0.5, 0, -rows / plane.height_m,
      rows / 2.0 - 0.5, 0, 0, 1;
  Eigen::Matrix3d m = to_texel * g.inverse();
  if (!distorted_) {
    Eigen::Matrix3d k_inv = camera_.K().inverse();
    m = m * k_inv;  // pixel → texel, one homography
  }
  // The third row of G⁻¹ gives 1/depth (> 0 in front). to_texel keeps that row.
  const int s = supersample_;
  const double inv_count = 1.0 / (s * s);
  const float* tex = plane.texture.ptr<float>(0);
  const std::size_t tex_step = plane.texture.step1();
  const double max_x = cols - 0.5, max_y = rows - 0.5;

  for (int v = box.y; v < box.y + box.height; ++v) {
    float* out_row = out.ptr<float>(v);
    for (int u = box.x; u < box.x + box.width; ++u) {
      double sum = 0;
      int hits = 0;
      for (std::size_t k = 0; k < sample_dx_.size(); ++k) {
        {
          const double us = u + sample_dx_[k];
          const double vs = v + sample_dy_[k];
          double px, py;
          if (distorted_) {
            const Eigen::Vector2d n = Normalized(us, vs);
            px = n.x();
            py = n.y();
          } else {
            px = us;
            py = vs;
          }
          const double w = m(2, 0) * px + m(2, 1) * py + m(2, 2);
          if (!(w > 0)) continue;
          const double tx = (m(0, 0) * px + m(0, 1) * py + m(0, 2)) / w;
          const double ty = (m(1, 0) * px + m(1, 1) * py + m(1, 2)) / w;
          if (!(tx >= -0.5 && tx < max_x && ty >= -0.5 && ty < max_y)) continue;
          ++hits;
          if (plane.nearest) {
            const int ix = std::min(cols - 1, static_cast<int>(tx + 0.5));
            const int iy = std::min(rows - 1, static_cast<int>(ty + 0.5));
            sum += tex[static_cast<std::size_t>(iy) * tex_step + static_cast<std::size_t>(ix)];
          } else {
            const double cx = std::clamp(tx, 0.0, cols - 1.0);
            const double cy = std::clamp(ty, 0.0, rows - 1.0);
            const int ix = std::min(cols - 2, static_cast<int>(cx));
            const int iy = std::min(rows - 2, static_cast<int>(cy));
            const double fx = cx - ix, fy = cy - iy;
            const float* t0 = tex + static_cast<std::size_t>(iy) * tex_step + ix;
            const float* t1 = t0 + tex_step;
            sum +=
                (t0[0] * (1 - fx) + t0[1] * fx) * (1 - fy) + (t1[0] * (1 - fx) + t1[1] * fx) * fy;
          }
        }
      }
      if (hits) {
        const double coverage = hits * inv_count;
        out_row[u] = static_cast<float>(out_row[u] * (1 - coverage) + sum * inv_count);
      }
    }
  }
}

}  // namespace vtp
