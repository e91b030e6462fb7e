#pragma once
/// @file
/// The pure renderer of CameraSim: textured planes seen by a pinhole camera with
/// distortion, rendered by inverse mapping with area integration.
///
/// Each pixel is sampled at S × S points in a multi-jittered pattern: one in each cell
/// of an S × S grid, each on its own row and column of an S² × S² grid, fine offsets
/// shuffled with a fixed seed (the same pattern in every pixel and every run). Each subsample's ray
/// (its undistorted normalized coordinates) is mapped into each plane by the exact plane-induced
/// homography, and the texel it lands on is looked up (nearest texel for hard-edged
/// textures such as markers, bilinear for smooth ones). The pixel's value is the mean
/// over its subsamples, background where no plane is hit: an area integral whose error
/// is a quantization of the edge position in steps of 1/S² px along either axis, so the edges and
/// corners of the image sit where the projected geometry says, to a small fraction of a pixel.
/// Planes are drawn far to near (painter's order) with their coverage as alpha.
///
/// Pixel convention (OpenCV's): the centre of pixel (u, v) is at (u, v), so pixel u
/// covers [u − 0.5, u + 0.5). A plane's frame P has its texture in its x-y plane, centred
/// at the origin, texel row 0 at y = +height/2 (the texture's top is +y) and column 0 at
/// x = −width/2, as cv::aruco puts a marker's corners.

#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "stages/vision/camera_model.h"

namespace vtp {

/// A textured rectangle. The texture is CV_32FC1, grey levels 0..255.
struct ScenePlane {
  std::string name;
  cv::Mat texture;
  double width_m = 0;    ///< physical extent of the whole texture along x
  double height_m = 0;   ///< along y
  bool nearest = false;  ///< nearest-texel lookup (sharp cells) instead of bilinear
};

class SceneRenderer {
 public:
  /// `supersample` S ≥ 1 (S × S subsamples per pixel); `background` grey level.
  SceneRenderer(const CameraModel& camera, int supersample, float background);

  /// Renders the planes at poses X_CP (plane in camera) into `out` (CV_32FC1 of the
  /// camera's size; reallocated only if its size or type differ). Planes with a corner
  /// behind or too near the camera (z < 1 mm) are skipped.
  void Render(std::span<const ScenePlane> planes, std::span<const Eigen::Isometry3d> X_CP,
              cv::Mat& out) const;

  /// Pixel bounding box [x0, x1) × [y0, y1) of a plane, clipped to the image; empty when
  /// off-image or behind the camera.
  cv::Rect Footprint(const ScenePlane& plane, const Eigen::Isometry3d& X_CP) const;

  const CameraModel& camera() const { return camera_; }
  int supersample() const { return supersample_; }

 private:
  void RenderPlane(const ScenePlane& plane, const Eigen::Isometry3d& X_CP, cv::Mat& out) const;
  /// Undistorted normalized coordinates of image point (u, v).
  Eigen::Vector2d Normalized(double u, double v) const;

  CameraModel camera_;
  int supersample_;
  std::vector<double> sample_dx_, sample_dy_;  ///< subsample offsets from the pixel centre
  float background_;
  bool distorted_;
  /// With distortion: undistorted normalized (x, y) at pixel corners (u − 0.5, v − 0.5),
  /// (width + 1) × (height + 1), CV_64FC2; subsamples interpolate bilinearly (the
  /// distortion is smooth at the pixel scale: the error is far below 1e-3 px).
  cv::Mat corner_rays_;
};

}  // namespace vtp
