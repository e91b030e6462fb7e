#include "bench/pipeline_bench_stages.h"

#include <cmath>

#include "stages/builtin_catalog.h"

namespace vtp::bench {

namespace {
std::int64_t PeriodOf(double rate_hz) {
  return rate_hz > 0 ? static_cast<std::int64_t>(std::llround(1e9 / rate_hz)) : 0;
}
}  // namespace

TactileReplay::TactileReplay(const Params& p) : p_(p), period_ns_(PeriodOf(p.rate_hz)) {}

void TactileReplay::Process() {
  const std::vector<TactileFrame>& rendered =
      SharedInputs().frames[static_cast<std::size_t>(p_.finger)];
  const TactileFrame& frame = rendered[static_cast<std::size_t>(next_) % rendered.size()];
  ++next_;
  // Virtual origins start one period in, so that every one is positive and increasing.
  frames.Emit(frame, p_.virtual_origin ? next_ * kTactilePeriodNs : NowNs());
  if (next_ >= p_.frames) Finish();
}

PoseReplay::PoseReplay(const Params& p) : p_(p), period_ns_(PeriodOf(p.rate_hz)) {}

void PoseReplay::Process() {
  const std::vector<MarkerPose>& rendered = SharedInputs().poses;
  const std::size_t k = p_.hold_first ? 0 : next_++ % rendered.size();
  poses.Emit(rendered[k], NowNs());
}

Kinematics::Kinematics(const Params& p)
    : period_ns_(PeriodOf(p.rate_hz)), pose_(FingerSensorPose(p.finger)) {}

void PoseCollector::Process() {
  while (in.Read(message_)) poses_.push_back(message_.payload);
}

const Catalog& BenchCatalog() {
  static const Catalog catalog = [] {
    Catalog c = BuiltinCatalog();
    c.Add<TactileReplay>();
    c.Add<PoseReplay>();
    c.Add<Kinematics>();
    c.Add<PoseCollector>();
    return c;
  }();
  return catalog;
}

}  // namespace vtp::bench
