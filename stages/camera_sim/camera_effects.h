#pragma once
/// @file
/// What real cameras add to CameraSim's ideal picture, none of which moves the truth:
/// vignetting and a lighting gradient (multiplicative, radially and along x), a linear
/// motion blur (a box of `motion_blur_px` along `motion_blur_angle_rad`, centred, so an
/// edge's blurred midpoint stays at the frame's truth), JPEG compression, and a gripper
/// finger (a dark bar with a round tip) beside or over the marker's right part. Order, as in
/// a camera: finger (in the scene) → optics (CameraSim's blur_sigma_px, vignetting,
/// gradient) → motion blur → sensor (gain, noise, 8 bits) → JPEG.

#include <array>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace vtp {

struct CameraEffects {
  double vignetting = 0;      ///< brightness lost at the image corners (0..0.9)
  double light_gradient = 0;  ///< gain 1 − g at the left edge … 1 + g at the right (0..0.9)
  double motion_blur_px = 0;  ///< length of the motion streak, pixels (0: none)
  double motion_blur_angle_rad = 0;
  int jpeg_quality = 0;  ///< 1..100; 0: no compression
  /// The finger's inner edge, in marker sides from the marker's right side inward
  /// (negative: in the quiet zone, beside the black border).
  double finger_overlap = 0;
  double finger_width_sides = 0;  ///< finger width, in marker sides; 0: no finger
  double finger_level = 45;       ///< its grey level

  bool any_optical() const { return vignetting > 0 || light_gradient > 0; }
};

/// Paints the finger into the float scene `scene` over the marker with corners
/// `corners_px` (OpenCV order): a bar coming from below the marker, its axis along the
/// marker's right side moved inward so that `finger_overlap` of the side is covered.
void PaintFinger(const CameraEffects& effects, const std::array<Eigen::Vector2d, 4>& corners_px,
                 cv::Mat& scene);
/// Vignetting and gradient, in place on a CV_32FC1 image.
void ApplyLighting(const CameraEffects& effects, cv::Mat& image);
/// Motion blur, in place on a CV_32FC1 image (`scratch` is reused).
void ApplyMotionBlur(const CameraEffects& effects, cv::Mat& image, cv::Mat& scratch);
/// JPEG round trip, in place on an 8-bit image.
void ApplyJpeg(const CameraEffects& effects, cv::Mat& image);

}  // namespace vtp
