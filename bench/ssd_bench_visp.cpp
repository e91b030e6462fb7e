#include "bench/ssd_bench_visp.h"

#include <cstring>
#include <vector>

#include <visp3/core/vpImage.h>
#include <visp3/tt/vpTemplateTrackerSSDInverseCompositional.h>
#include <visp3/tt/vpTemplateTrackerWarpAffine.h>

namespace vtp::bench {

class VispImage {
 public:
  vpImage<unsigned char> image;
};

std::shared_ptr<const VispImage> ToVispImage(const cv::Mat& grey) {
  auto out = std::make_shared<VispImage>();
  out->image.resize(static_cast<unsigned>(grey.rows), static_cast<unsigned>(grey.cols));
  for (int r = 0; r < grey.rows; ++r) {
    std::memcpy(out->image[r], grey.ptr(r), static_cast<std::size_t>(grey.cols));
  }
  return out;
}

struct VispAffineTracker::Impl {
  vpTemplateTrackerWarpAffine warp;
  vpTemplateTrackerSSDInverseCompositional tracker{&warp};
  vpTemplateTrackerZone zone;
};

VispAffineTracker::VispAffineTracker(const VispImage& first, const cv::Rect& box, int levels,
                                     int max_iterations)
    : impl_(std::make_unique<Impl>()) {
  impl_->tracker.setSampling(1, 1);
  impl_->tracker.setLambda(0.001);
  impl_->tracker.setIterationMax(static_cast<unsigned>(max_iterations));
  impl_->tracker.setPyramidal(static_cast<unsigned>(levels), 0);
  const double x0 = box.x;
  const double y0 = box.y;
  const double x1 = box.x + box.width - 1;
  const double y1 = box.y + box.height - 1;
  // Two triangles; vpImagePoint is (row, column).
  const std::vector<vpImagePoint> corners = {vpImagePoint(y0, x0), vpImagePoint(y0, x1),
                                             vpImagePoint(y1, x1), vpImagePoint(y0, x0),
                                             vpImagePoint(y1, x1), vpImagePoint(y1, x0)};
  impl_->tracker.initFromPoints(first.image, corners);
}

VispAffineTracker::~VispAffineTracker() = default;

std::array<double, 2> VispAffineTracker::Track(const VispImage& frame) {
  impl_->tracker.track(frame.image);
  impl_->warp.warpZone(impl_->tracker.getZoneRef(), impl_->tracker.getp(), impl_->zone);
  const vpImagePoint c = impl_->zone.getCenter();
  return {c.get_j(), c.get_i()};
}

}  // namespace vtp::bench
