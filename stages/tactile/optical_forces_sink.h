#pragma once
/// @file
/// OpticalForcesSink: the end of an optical tactile chain. It counts frames, frames with
/// each array flag and skipped (malformed) ones, and can print a one-line summary every
/// N frames.
///
/// Ports: in `forces` (OpticalForces).
///
///   forces_sink:
///     kind: OpticalForcesSink
///     params: {print_every: 0}

#include <cstdint>
#include <string_view>

#include "pipeline/stage.h"
#include "stages/tactile/optical_three_axis.h"

namespace vtp {

struct OpticalForcesSinkParams {
  std::int64_t print_every = 0;

  template <class V>
  void Visit(V& v) {
    v("print_every", print_every, "print a one-line summary every N frames; 0: silent")
        .NonNegative();
  }
};

class OpticalForcesSink final : public StageOf<OpticalForcesSink> {
 public:
  using Params = OpticalForcesSinkParams;
  static constexpr std::string_view kKind = "OpticalForcesSink";
  static constexpr std::string_view kDoc =
      "consumes optical three-axis forces; counts frames and flags, prints every N frames";

  explicit OpticalForcesSink(const Params& p) : p_(p) {}
  void Process() override;

  std::uint64_t received() const { return received_; }
  std::uint64_t touch_frames() const { return touch_frames_; }
  std::uint64_t slip_frames() const { return slip_frames_; }
  std::uint64_t over_frames() const { return over_frames_; }
  /// The largest total normal force seen, N.
  double peak_total_normal_n() const { return peak_total_normal_n_; }

  InputPort<OpticalForces> forces{*this, "forces"};

 private:
  Params p_;
  Message<OpticalForces> message_;
  std::uint64_t received_ = 0;
  std::uint64_t touch_frames_ = 0;
  std::uint64_t slip_frames_ = 0;
  std::uint64_t over_frames_ = 0;
  double peak_total_normal_n_ = 0;
};

}  // namespace vtp
