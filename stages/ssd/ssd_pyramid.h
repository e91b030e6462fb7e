#pragma once
/// @file
/// The image side of SSD tracking: a Gaussian pyramid (cv::pyrDown's kernel) of one region of
/// interest (never the whole frame) in preallocated buffers, and the bilinear sampler that reads a
/// warped template grid out of one of its levels.
///
/// Pixel convention: level l of a pyramid whose region starts at image pixel o (level 0)
/// holds at its pixel q the (filtered) image at o + 2^l · q, cv::pyrDown's convention.

#include <array>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace vtp::ssd {

/// A grey 8-bit view of `frame`(rect): a header into the frame when it is CV_8UC1, or
/// `buffer` (grown only when too small) holding the conversion of a BGR/BGRA region.
/// `rect` must lie inside the frame.
cv::Mat GreyRegion(const cv::Mat& frame, const cv::Rect& rect, cv::Mat& buffer);

/// cv::pyrDown's 5 × 5 Gaussian ([1 4 6 4 1] / 16 each way, reflect-101 border, rounded)
/// and decimation, into `dst` of ((cols + 1) / 2, (rows + 1) / 2) — single-threaded:
/// for regions this small, cv::pyrDown's thread-pool dispatch cost more than the filter.
/// `row` is scratch (grown to cols + 4).
void PyrDown(const cv::Mat& src, cv::Mat& dst, std::vector<int>& row);

class RoiPyramid {
 public:
  static constexpr int kMaxLevels = 6;

  /// Builds `levels` levels of `frame` restricted to `roi` (clipped to the frame by the
  /// caller). Allocates only when a level outgrows its buffer.
  void Build(const cv::Mat& frame, const cv::Rect& roi, int levels);

  const cv::Mat& level(int l) const { return views_[l]; }
  /// Image pixel (level 0) of the region's origin.
  const cv::Point& origin() const { return origin_; }
  int levels() const { return levels_; }

 private:
  std::array<cv::Mat, kMaxLevels> buffers_;
  std::array<cv::Mat, kMaxLevels> views_;
  cv::Mat grey_;
  std::vector<int> row_;
  cv::Point origin_;
  int levels_ = 0;
};

/// Samples the CV_8UC1 image `img` bilinearly at G · (i − cx, j − cy, 1) for the grid
/// i < w, j < h, writing out[j · w + i]; points whose 2 × 2 neighbourhood leaves the
/// image get −1. Returns how many did. `projective`: divide by the third row (otherwise
/// its last row is taken as (0, 0, 1)).
int SampleWarpedGrid(const cv::Mat& img, const Eigen::Matrix3d& G, bool projective, int w, int h,
                     float* out);

}  // namespace vtp::ssd
