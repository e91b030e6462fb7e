#include "pipeline/clock.h"

#include <chrono>
#include <limits>

namespace vtp {

std::int64_t MeasureUtcOffsetNs() {
  using std::chrono::nanoseconds;
  const auto ns = [](auto time_point) {
    return std::chrono::duration_cast<nanoseconds>(time_point.time_since_epoch()).count();
  };
  std::int64_t best_width = std::numeric_limits<std::int64_t>::max();
  std::int64_t offset = 0;
  for (int i = 0; i < 9; ++i) {
    const std::int64_t before = ns(std::chrono::steady_clock::now());
    const std::int64_t utc = ns(std::chrono::system_clock::now());
    const std::int64_t after = ns(std::chrono::steady_clock::now());
    if (after - before < best_width) {
      best_width = after - before;
      offset = utc - (before + (after - before) / 2);
    }
  }
  return offset;
}

}  // namespace vtp
