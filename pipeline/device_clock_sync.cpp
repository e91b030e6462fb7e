#include "pipeline/device_clock_sync.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace vtp {

DeviceClockSync::DeviceClockSync(Options options) : options_(options) {
  if (!(options_.ticks_per_s > 0)) throw std::invalid_argument("ticks_per_s must be > 0");
  if (options_.bin_ns <= 0 || options_.window_ns < options_.bin_ns) {
    throw std::invalid_argument("need 0 < bin_ns <= window_ns");
  }
  if (options_.anchor_ns < 0 || options_.min_latency_ns < 0 || options_.outlier_ns < 0 ||
      options_.max_delay_ns <= 0) {
    throw std::invalid_argument("anchor, latency, outlier and max delay must be >= 0");
  }
  options_.reset_after = std::max(options_.reset_after, 1);
}

void DeviceClockSync::Reset() {
  started_ = false;
  bins_.clear();
  hull_.clear();
  rejected_.clear();
  hull_dirty_ = false;
}

std::int64_t DeviceClockSync::HostNs(std::uint64_t device_ticks, std::int64_t receive_host_ns) {
  ++counters_.frames;
  const std::int64_t bound = receive_host_ns - options_.min_latency_ns;
  if (!started_) {
    Start(device_ticks, receive_host_ns);
    return std::min(Estimate(0), bound);
  }
  std::uint64_t rel = 0, wraps = 0;
  bool reject = false;
  Point p;
  if (!Unwrap(device_ticks, receive_host_ns, &rel, &wraps)) {
    ++counters_.late_outliers;
    reject = true;
  } else {
    p.x = static_cast<double>(rel) * (1e9 / options_.ticks_per_s);
    p.y = static_cast<double>(receive_host_ns - origin_host_ns_) - p.x;
    const double residual = p.y - LineAt(p.x);
    const bool settled = bins_.back().x - bins_.front().x >= options_.settle_ns;
    const auto max_delay = static_cast<double>(options_.max_delay_ns);
    if (residual > max_delay) {
      ++counters_.late_outliers;
      reject = true;
    } else if (residual < -max_delay ||
               (settled && residual < -static_cast<double>(options_.outlier_ns))) {
      ++counters_.early_outliers;
      reject = true;
    }
  }
  if (!reject) {
    rejected_.clear();
    counters_.wraps += wraps;
    Fit(p, rel, device_ticks, receive_host_ns);
    return std::min(Estimate(p.x), bound);
  }
  rejected_.push_back({device_ticks, receive_host_ns});
  if (static_cast<int>(rejected_.size()) < options_.reset_after) return bound;
  // A reset: restart from the rejected frames (they agree with each other, not the fit).
  ++counters_.resets;
  std::vector<Pending> replay = std::move(rejected_);
  rejected_.clear();
  Start(replay.front().ticks, replay.front().receive_ns);
  for (std::size_t i = 1; i < replay.size(); ++i) {
    const Pending& f = replay[i];
    if (!Unwrap(f.ticks, f.receive_ns, &rel, &wraps)) {
      Start(f.ticks, f.receive_ns);
      continue;
    }
    Point q;
    q.x = static_cast<double>(rel) * (1e9 / options_.ticks_per_s);
    q.y = static_cast<double>(f.receive_ns - origin_host_ns_) - q.x;
    counters_.wraps += wraps;
    Fit(q, rel, f.ticks, f.receive_ns);
  }
  return std::min(Estimate(newest_x_), bound);
}

void DeviceClockSync::Start(std::uint64_t ticks, std::int64_t receive_ns) {
  Reset();
  started_ = true;
  origin_host_ns_ = receive_ns;
  Fit(Point{}, 0, ticks, receive_ns);
}

bool DeviceClockSync::Unwrap(std::uint64_t ticks, std::int64_t receive_ns, std::uint64_t* rel_ticks,
                             std::uint64_t* wraps) const {
  const std::uint64_t m = options_.wrap_ticks;
  std::uint64_t delta = 0;
  *wraps = 0;
  if (m == 0) {
    if (ticks < last_ticks_) return false;
    delta = ticks - last_ticks_;
  } else {
    const std::uint64_t last = last_ticks_ % m;
    delta = (ticks % m + m - last) % m;
    // A host gap of more than half a wrap: the wraps it implies were missed.
    const double host_ticks =
        static_cast<double>(receive_ns - last_receive_ns_) * options_.ticks_per_s / 1e9;
    if (host_ticks > static_cast<double>(m) / 2) {
      const double k =
          std::round((host_ticks - static_cast<double>(delta)) / static_cast<double>(m));
      if (k > 0) delta += static_cast<std::uint64_t>(k) * m;
    }
    *wraps = (last + delta) / m;
  }
  *rel_ticks = last_rel_ticks_ + delta;
  return true;
}

void DeviceClockSync::Fit(const Point& p, std::uint64_t rel_ticks, std::uint64_t ticks,
                          std::int64_t receive_ns) {
  ++counters_.fitted;
  last_ticks_ = ticks;
  last_rel_ticks_ = rel_ticks;
  last_receive_ns_ = receive_ns;
  newest_x_ = p.x;
  const auto bin_ns = static_cast<double>(options_.bin_ns);
  if (!bins_.empty() && std::floor(bins_.back().x / bin_ns) == std::floor(p.x / bin_ns)) {
    if (p.y < bins_.back().y) {
      bins_.back() = p;
      hull_dirty_ = true;
    }
  } else {
    bins_.push_back(p);
    hull_dirty_ = true;
  }
  const double oldest = p.x - static_cast<double>(options_.window_ns);
  while (bins_.front().x < oldest) {
    bins_.pop_front();
    hull_dirty_ = true;
  }
}

void DeviceClockSync::Rehull() const {
  // Andrew's monotone chain, lower half; the bins are already sorted by x.
  hull_.clear();
  for (const Point& p : bins_) {
    while (hull_.size() >= 2) {
      const Point& a = hull_[hull_.size() - 2];
      const Point& b = hull_.back();
      const double cross = (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
      if (cross > 0) break;  // a, b, p turn left: b stays on the lower hull
      hull_.pop_back();
    }
    hull_.push_back(p);
  }
  hull_dirty_ = false;
}

double DeviceClockSync::LineAt(double x) const {
  if (hull_dirty_) Rehull();
  if (hull_.size() == 1) return hull_.front().y;  // one point: the nominal rate
  const double anchor =
      std::max(newest_x_ - static_cast<double>(options_.anchor_ns), hull_.front().x);
  auto it = std::upper_bound(hull_.begin(), hull_.end(), anchor,
                             [](double v, const Point& p) { return v < p.x; });
  std::size_t i = it == hull_.begin() ? 0 : static_cast<std::size_t>(it - hull_.begin()) - 1;
  i = std::min(i, hull_.size() - 2);
  const Point& a = hull_[i];
  const Point& b = hull_[i + 1];
  return a.y + (b.y - a.y) / (b.x - a.x) * (x - a.x);
}

std::int64_t DeviceClockSync::Estimate(double x) const {
  return origin_host_ns_ + std::llround(x + LineAt(x)) - options_.min_latency_ns;
}

double DeviceClockSync::drift_ppm() const {
  if (!started_) return 0;
  const double m = LineAt(newest_x_ + 1e9) - LineAt(newest_x_);  // residual per device s
  return (1.0 / (1.0 + m / 1e9) - 1.0) * 1e6;
}

}  // namespace vtp
