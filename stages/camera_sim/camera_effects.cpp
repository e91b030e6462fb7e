#include "stages/camera_sim/camera_effects.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace vtp {

void PaintFinger(const CameraEffects& effects, const std::array<Eigen::Vector2d, 4>& corners_px,
                 cv::Mat& scene) {
  if (effects.finger_width_sides <= 0) return;
  const Eigen::Vector2d right_mid = 0.5 * (corners_px[1] + corners_px[2]);
  const Eigen::Vector2d left_mid = 0.5 * (corners_px[0] + corners_px[3]);
  const Eigen::Vector2d across = right_mid - left_mid;  // marker's x axis, one side long
  const double side_px = across.norm();
  if (!(side_px > 1)) return;
  const Eigen::Vector2d x_dir = across / side_px;
  const Eigen::Vector2d down =
      0.5 * (corners_px[3] + corners_px[2]) - 0.5 * (corners_px[0] + corners_px[1]);  // marker's −y
  const Eigen::Vector2d y_dir = down.normalized();
  const double half_width_px = 0.5 * effects.finger_width_sides * side_px;
  // The finger's inner edge lies finger_overlap of the side in from the right side.
  const Eigen::Vector2d axis_point =
      right_mid + x_dir * (half_width_px - effects.finger_overlap * side_px);
  const Eigen::Vector2d tip = axis_point - y_dir * (0.25 * side_px);  // above the middle
  const double reach_px = 4.0 * (scene.rows + scene.cols);
  const Eigen::Vector2d base = tip + y_dir * reach_px;
  const auto pt = [](const Eigen::Vector2d& p) {
    constexpr int kShift = 4;  // 1/16 px
    return cv::Point(static_cast<int>(std::lround(p.x() * (1 << kShift))),
                     static_cast<int>(std::lround(p.y() * (1 << kShift))));
  };
  const Eigen::Vector2d n = x_dir * half_width_px;
  const std::vector<cv::Point> bar{pt(tip - n), pt(tip + n), pt(base + n), pt(base - n)};
  const cv::Scalar level(effects.finger_level);
  cv::fillConvexPoly(scene, bar, level, cv::LINE_AA, 4);
  cv::circle(scene, pt(tip), static_cast<int>(std::lround(half_width_px * 16)), level, cv::FILLED,
             cv::LINE_AA, 4);
}

void ApplyLighting(const CameraEffects& effects, cv::Mat& image) {
  if (!effects.any_optical()) return;
  const double cx = 0.5 * (image.cols - 1), cy = 0.5 * (image.rows - 1);
  const double r2_corner = cx * cx + cy * cy;
  for (int r = 0; r < image.rows; ++r) {
    float* row = image.ptr<float>(r);
    const double dy = r - cy;
    for (int c = 0; c < image.cols; ++c) {
      const double dx = c - cx;
      const double vignette = 1 - effects.vignetting * (dx * dx + dy * dy) / r2_corner;
      const double gradient = 1 + effects.light_gradient * dx / std::max(cx, 1.0);
      row[c] = static_cast<float>(row[c] * vignette * gradient);
    }
  }
}

void ApplyMotionBlur(const CameraEffects& effects, cv::Mat& image, cv::Mat& scratch) {
  if (effects.motion_blur_px < 1) return;
  // A centred line of length L, drawn anti-aliased into an odd kernel, normalized.
  const int half = static_cast<int>(std::ceil(effects.motion_blur_px / 2)) + 1;
  cv::Mat kernel = cv::Mat::zeros(2 * half + 1, 2 * half + 1, CV_32F);
  const double dx = 0.5 * effects.motion_blur_px * std::cos(effects.motion_blur_angle_rad);
  const double dy = 0.5 * effects.motion_blur_px * std::sin(effects.motion_blur_angle_rad);
  constexpr int kSamples = 64;
  for (int i = 0; i <= kSamples; ++i) {
    const double s = -1 + 2.0 * i / kSamples;
    const double x = half + s * dx, y = half + s * dy;
    const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
    const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
    kernel.at<float>(y0, x0) += (1 - fx) * (1 - fy);
    kernel.at<float>(y0, x0 + 1) += fx * (1 - fy);
    kernel.at<float>(y0 + 1, x0) += (1 - fx) * fy;
    kernel.at<float>(y0 + 1, x0 + 1) += fx * fy;
  }
  kernel /= cv::sum(kernel)[0];
  cv::filter2D(image, scratch, CV_32F, kernel, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  scratch.copyTo(image);
}

void ApplyJpeg(const CameraEffects& effects, cv::Mat& image) {
  if (effects.jpeg_quality <= 0) return;
  std::vector<std::uint8_t> bytes;
  cv::imencode(".jpg", image, bytes, {cv::IMWRITE_JPEG_QUALITY, effects.jpeg_quality});
  const int flags = image.channels() == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR;
  cv::imdecode(bytes, flags).copyTo(image);
}

}  // namespace vtp
