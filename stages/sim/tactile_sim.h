#pragma once
/// @file
/// TactileSim: a tactile array pressed by a spherical indenter, with ground truth.
///
/// A sphere presses (ramp up, hold, release, rest: one cycle per `press_period_s`) while
/// moving on a circle over the array. The pressure under it is Hertzian,
/// p(r) = p0·sqrt(1 − r²/a²) with contact radius a ∝ F^(1/3) and p0 = 3F/(2πa²), sampled
/// at each taxel centre; counts = baseline + counts_per_n × taxel force + noise, clipped
/// to a 12-bit ADC. The truth port carries the true centroid and force.
///
/// Ports: out `frames` (TactileFrame, raw counts), out `truth` (ContactTruth).
///
///   left_array:
///     kind: TactileSim
///     params: {rows: 16, cols: 16, pitch_m: 0.005, rate_hz: 1000, seed: 1}

#include <cstdint>
#include <string_view>

#include "pipeline/config_error.h"
#include "pipeline/stage.h"
#include "stages/sim/random.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

struct TactileSimParams {
  int rows = 16;
  int cols = 16;
  double pitch_m = 0.005;
  double rate_hz = 1000;
  std::int64_t seed = 1;
  double noise_counts = 2.0;
  double baseline_counts = 100;
  double counts_per_n = 4000;
  double peak_force_n = 2.0;
  double contact_radius_m = 0.008;  // at peak force
  double press_period_s = 2.0;
  double path_radius_m = 0.02;
  double path_period_s = 5.0;

  template <class V>
  void Visit(V& v) {
    v("rows", rows, "taxel rows");
    v("cols", cols, "taxel columns");
    v("pitch_m", pitch_m, "centre-to-centre taxel spacing");
    v("rate_hz", rate_hz, "frame rate");
    v("seed", seed, "random seed: the same seed gives the same frames");
    v("noise_counts", noise_counts, "standard deviation of additive noise, in ADC counts");
    v("baseline_counts", baseline_counts, "reading of an unloaded taxel, in ADC counts");
    v("counts_per_n", counts_per_n, "ADC counts per newton on one taxel");
    v("peak_force_n", peak_force_n, "indenter force while holding");
    v("contact_radius_m", contact_radius_m, "Hertz contact radius at peak force");
    v("press_period_s", press_period_s, "one press-hold-release-rest cycle");
    v("path_radius_m", path_radius_m, "radius of the indenter's circular path");
    v("path_period_s", path_period_s, "time for one turn of the path");
  }
  void Validate() const;
};

/// The pure model: frame and truth at time t.
class TactileSimModel {
 public:
  explicit TactileSimModel(const TactileSimParams& p);
  /// Fills `frame` and `truth` for time `t_s` since the start.
  void Render(double t_s, TactileFrame& frame, ContactTruth& truth);

 private:
  TactileSimParams p_;
  Random random_;
};

class TactileSim final : public Stage {
 public:
  using Params = TactileSimParams;
  static constexpr std::string_view kKind = "TactileSim";
  static constexpr std::string_view kDoc =
      "tactile array under a moving spherical indenter, with ground truth";

  explicit TactileSim(const Params& p);
  std::string_view kind() const override { return kKind; }
  std::int64_t period_ns() const override { return period_ns_; }
  void Process() override;

  OutputPort<TactileFrame> frames{*this, "frames"};
  OutputPort<ContactTruth> truth{*this, "truth"};

 private:
  TactileSimModel model_;
  std::int64_t period_ns_;
  std::int64_t start_ns_ = -1;
  TactileFrame frame_;
  ContactTruth truth_;
};

}  // namespace vtp
