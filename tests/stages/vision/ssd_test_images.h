#pragma once
// Images for the SSD tracker tests: the ArUco tutorial photograph (real texture) and
// known warps of it.

#include <gtest/gtest.h>

#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace vtp::ssd::testing {

inline const char* kPhotoPath = "../shared/data/aruco-tutorial/singlemarkersoriginal.jpg";

/// The photograph, grey (640 × 480); the tests run from the project root.
inline cv::Mat LoadPhoto() {
  cv::Mat photo = cv::imread(kPhotoPath, cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(photo.empty()) << "cannot read " << kPhotoPath;
  return photo;
}

/// `src` moved by A (a source pixel p lands at A·p), cubic interpolation.
inline cv::Mat WarpImage(const cv::Mat& src, const Eigen::Matrix3d& A) {
  cv::Mat m(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m.at<double>(i, j) = A(i, j);
  }
  cv::Mat out;
  cv::warpPerspective(src, out, m, src.size(), cv::INTER_CUBIC, cv::BORDER_REPLICATE);
  return out;
}

/// A about the point (cx, cy): rotation, scale, shear and translation.
inline Eigen::Matrix3d AffineAbout(double cx, double cy, double angle_rad, double scale,
                                   double shear, double tx, double ty) {
  Eigen::Matrix3d to = Eigen::Matrix3d::Identity();
  to(0, 2) = -cx;
  to(1, 2) = -cy;
  Eigen::Matrix3d back = Eigen::Matrix3d::Identity();
  back(0, 2) = cx + tx;
  back(1, 2) = cy + ty;
  Eigen::Matrix3d l = Eigen::Matrix3d::Identity();
  const double c = std::cos(angle_rad) * scale;
  const double s = std::sin(angle_rad) * scale;
  l(0, 0) = c;
  l(0, 1) = -s + shear;
  l(1, 0) = s;
  l(1, 1) = c;
  return back * l * to;
}

/// Textured 32 px boxes of the photograph (on and around the markers).
inline std::vector<cv::Rect> PhotoBoxes(int side) {
  const int centres[][2] = {{384, 330}, {452, 272}, {214, 257}, {316, 198}, {410, 174}, {210, 166}};
  std::vector<cv::Rect> boxes;
  for (const auto& c : centres) boxes.emplace_back(c[0] - side / 2, c[1] - side / 2, side, side);
  return boxes;
}

}  // namespace vtp::ssd::testing
