#include "bench/pipeline_bench_stages.h"

#include <algorithm>
#include <cmath>

#include "stages/builtin_catalog.h"

namespace vtp::bench {

namespace {
std::int64_t PeriodOf(double rate_hz) {
  return rate_hz > 0 ? static_cast<std::int64_t>(std::llround(1e9 / rate_hz)) : 0;
}
}  // namespace

TactileReplay::TactileReplay(const Params& p)
    : p_(p),
      period_ns_(PeriodOf(p.rate_hz)),
      origin_(p.origin == "slot"      ? Origin::kSlot
              : p.origin == "virtual" ? Origin::kVirtual
                                      : Origin::kEmit) {}

void TactileReplay::Process() {
  const std::vector<TactileFrame>& rendered =
      SharedInputs().frames[static_cast<std::size_t>(p_.finger)];
  const TactileFrame& frame = rendered[static_cast<std::size_t>(next_) % rendered.size()];
  ++next_;
  const std::int64_t now = NowNs();
  std::int64_t origin = now;
  if (origin_ == Origin::kVirtual) {
    origin = next_ * kTactilePeriodNs;  // from one period in: positive and increasing
  } else if (origin_ == Origin::kSlot) {
    // The executor emits at start + m·period, never before; after a late frame it skips
    // the slots missed and keeps the phase. start is not known here: its estimate is the
    // earliest now − m·period seen (an estimate too late by d makes a frame less than d
    // late fall into the slot before, which max() corrects).
    if (slot0_ns_ < 0) slot0_ns_ = now;
    last_slot_ = std::max(last_slot_ + 1, (now - slot0_ns_) / period_ns_);
    slot0_ns_ = std::min(slot0_ns_, now - last_slot_ * period_ns_);
    origin = slot0_ns_ + last_slot_ * period_ns_;  // <= now
  }
  frames.Emit(frame, origin);
  if (next_ >= p_.frames) {
    Finish();
    TactileSourcesFinished().Add();
  }
}

void FinishedSources::Reset() {
  std::lock_guard<std::mutex> lock(mutex_);
  finished_ = 0;
}

void FinishedSources::Add() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++finished_;
  }
  changed_.notify_all();
}

bool FinishedSources::WaitFor(int count, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  return changed_.wait_for(lock, timeout, [&] { return finished_ >= count; });
}

FinishedSources& TactileSourcesFinished() {
  static FinishedSources finished;
  return finished;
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
    c.Add<ArrayReplay>();
    c.Add<Kinematics>();
    c.Add<PoseCollector>();
    return c;
  }();
  return catalog;
}

}  // namespace vtp::bench
