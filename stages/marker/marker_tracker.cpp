#include "stages/marker/marker_tracker.h"

#include <algorithm>
#include <cmath>

namespace vtp {

namespace {

cv::Point2f Centre(const DetectedMarker& m) {
  cv::Point2f c(0, 0);
  for (const cv::Point2f& p : m.corners) c += p * 0.25f;
  return c;
}

}  // namespace

void MarkerTracker::PredictRegions(const cv::Size& size) {
  regions_.clear();
  const cv::Rect image(0, 0, size.width, size.height);
  for (const Track& t : tracks_) {
    float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f, side = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const cv::Point2f p = t.last.corners[k] + t.velocity_px;
      x0 = std::min(x0, p.x);
      y0 = std::min(y0, p.y);
      x1 = std::max(x1, p.x);
      y1 = std::max(y1, p.y);
      side += static_cast<float>(cv::norm(t.last.corners[k] - t.last.corners[(k + 1) % 4])) / 4;
    }
    const float speed = std::hypot(t.velocity_px.x, t.velocity_px.y);
    const float margin = std::max(static_cast<float>(options_.min_margin_px),
                                  static_cast<float>(options_.margin_sides) * side + speed);
    cv::Rect r(cv::Point(static_cast<int>(std::floor(x0 - margin)),
                         static_cast<int>(std::floor(y0 - margin))),
               cv::Point(static_cast<int>(std::ceil(x1 + margin)) + 1,
                         static_cast<int>(std::ceil(y1 + margin)) + 1));
    r &= image;
    if (!r.empty()) regions_.push_back(r);
  }
  // Overlapping regions become one, so a marker is never found twice.
  for (bool merged = true; merged;) {
    merged = false;
    for (std::size_t i = 0; i < regions_.size() && !merged; ++i) {
      for (std::size_t j = i + 1; j < regions_.size(); ++j) {
        if ((regions_[i] & regions_[j]).empty()) continue;
        regions_[i] |= regions_[j];
        regions_.erase(regions_.begin() + static_cast<std::ptrdiff_t>(j));
        merged = true;
        break;
      }
    }
  }
}

void MarkerTracker::Update(const std::vector<DetectedMarker>& found) {
  next_.clear();
  for (const DetectedMarker& m : found) {
    Track t{m, {0, 0}};
    for (const Track& old : tracks_) {
      if (old.last.id == m.id) t.velocity_px = Centre(m) - Centre(old.last);
    }
    next_.push_back(t);
  }
  tracks_.swap(next_);
}

void MarkerTracker::Detect(const cv::Mat& gray, std::vector<DetectedMarker>& out) {
  out.clear();
  tracked_ = false;
  const bool periodic_full =
      options_.full_frame_every > 0 && frames_since_full_ + 1 >= options_.full_frame_every;
  if (options_.enabled && !tracks_.empty() && !periodic_full) {
    PredictRegions(gray.size());
    for (const cv::Rect& r : regions_) detector_.Detect(gray, r, out);
    bool all_found = true;
    for (const Track& t : tracks_) {
      const bool found = std::any_of(out.begin(), out.end(),
                                     [&](const DetectedMarker& m) { return m.id == t.last.id; });
      all_found = all_found && found;
    }
    if (all_found) {
      tracked_ = true;
      ++frames_since_full_;
      Update(out);
      return;
    }
    out.clear();  // lost one: search the whole frame
  }
  detector_.Detect(gray, cv::Rect(), out);
  frames_since_full_ = 0;
  Update(out);
}

}  // namespace vtp
