#pragma once
/// @file
/// What the plot tests look at in a written figure: its size, and how many pixels of a
/// region are not white or are exactly one series colour (series are drawn without
/// antialiasing, so their colour survives on the image).

#include <gtest/gtest.h>

#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

namespace vtp::plot::testing {

/// Pixels of `region` of `image` that are exactly `colour` (BGR).
inline int CountColour(const cv::Mat& image, const cv::Rect& region, const cv::Scalar& colour) {
  cv::Mat mask;
  cv::inRange(image(region), colour, colour, mask);
  return cv::countNonZero(mask);
}

/// Pixels of `region` that are not white.
inline int CountNonWhite(const cv::Mat& image, const cv::Rect& region) {
  return region.area() - CountColour(image, region, {255, 255, 255});
}

/// The data region of a one-panel 960x540 figure, left of where the legend sits.
inline const cv::Rect kLeftOfLegend{90, 80, 480, 380};

/// Reads `path` (failing the test when it is missing) and checks its size.
inline cv::Mat ReadFigure(const std::string& path, const cv::Size& size) {
  cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  EXPECT_FALSE(image.empty()) << path << " was not written";
  if (!image.empty()) {
    EXPECT_EQ(image.size(), size) << path;
  }
  return image;
}

}  // namespace vtp::plot::testing
