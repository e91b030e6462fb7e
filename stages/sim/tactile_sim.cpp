#include "stages/sim/tactile_sim.h"

#include <cmath>

namespace vtp {

TactileSim::TactileSim(const Params& p)
    : model_(p), period_ns_(static_cast<std::int64_t>(std::llround(1e9 / p.rate_hz))) {}

void TactileSim::Process() {
  const std::int64_t now = NowNs();
  if (start_ns_ < 0) start_ns_ = now;
  model_.Render(static_cast<double>(now - start_ns_) * 1e-9, frame_, truth_);
  frames.Emit(frame_, now);
  truth.Emit(truth_, now);
}

}  // namespace vtp
