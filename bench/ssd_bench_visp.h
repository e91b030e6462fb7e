#pragma once
/// @file
/// ViSP's vpTemplateTrackerSSDInverseCompositional for ssd_bench, behind an interface free
/// of ViSP headers: ViSP 3.5's headers do not compile as C++20, so ssd_bench_visp.cpp is
/// built as C++17.

#include <array>
#include <memory>

#include <opencv2/core.hpp>

namespace vtp::bench {

/// A frame converted to ViSP's image type (once, outside the timed loop).
class VispImage;
std::shared_ptr<const VispImage> ToVispImage(const cv::Mat& grey);

class VispAffineTracker {
 public:
  /// Affine warp, `levels` pyramid levels down to level 0, sampling 1 × 1.
  VispAffineTracker(const VispImage& first, const cv::Rect& box, int levels, int max_iterations);
  ~VispAffineTracker();
  /// Tracks into `frame`; the centre of the warped zone (x, y), pixels.
  std::array<double, 2> Track(const VispImage& frame);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vtp::bench
