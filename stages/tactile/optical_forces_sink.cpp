#include "stages/tactile/optical_forces_sink.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace vtp {

void OpticalForcesSink::Process() {
  if (!forces.Read(message_)) return;
  const OpticalForces& f = message_.payload;
  if (f.count < 0 || f.count > kMaxOpticalElements || !std::isfinite(f.total_normal_n)) {
    CountBadInput();
    return;
  }
  ++received_;
  if (f.flags & kFlagTouch) ++touch_frames_;
  if (f.flags & kFlagSlip) ++slip_frames_;
  if (f.flags & kFlagOver) ++over_frames_;
  peak_total_normal_n_ = std::max(peak_total_normal_n_, f.total_normal_n);
  if (p_.print_every > 0 && received_ % static_cast<std::uint64_t>(p_.print_every) == 0) {
    const double max_n = f.max_force_element >= 0
                             ? f.elements[static_cast<std::size_t>(f.max_force_element)].force_n.z()
                             : 0.0;
    std::printf("%s: frame %llu  total %.3f N  max %.3f N at element %d  flags%s%s%s%s%s\n",
                name().c_str(), static_cast<unsigned long long>(message_.seq), f.total_normal_n,
                max_n, f.max_force_element, f.flags & kFlagSearch ? " SEARCH" : "",
                f.flags & kFlagMove ? " MOVE" : "", f.flags & kFlagTouch ? " TOUCH" : "",
                f.flags & kFlagSlip ? " SLIP" : "", f.flags & kFlagOver ? " OVER" : "");
  }
}

}  // namespace vtp
