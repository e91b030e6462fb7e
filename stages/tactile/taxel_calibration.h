#pragma once
/// @file
/// TaxelCalibration: raw taxel counts to per-taxel pressure (issue 3).
///
/// Tares the first `tare_frames` frames (no output for them), then per frame subtracts a
/// baseline that follows slow drift but freezes around contacts, applies per-taxel gain
/// and piecewise-linear curves, fills dead, NaN and saturated taxels from their
/// neighbours and removes crosstalk (see calibration_core.h for the algorithm and
/// calibration_file.h for the file). Without a `calibration` file every taxel has gain
/// `gain_pa_per_count`, offset 0 and no curve; a `pwl_file` (tactile_filters YAML) then
/// applies to every taxel, or `saturation_pressure_pa` inverts the exponential saturation
/// R(q) = p_sat (1 − exp(−q / p_sat)) of a sensor family's datasheet on every taxel (the
/// curve `vtpipe calibrate` writes for a fitted p_sat, over q in [−0.05, 2] p_sat).
/// That is the nominal calibration of an array that has no calibration file yet: a
/// linear gain alone reads a saturating sensor low by about q / (2 p_sat) (−4 % at
/// 4 kPa on TactileSim's default 50 kPa), which the plant graphs' force loops inherit.
///
/// Malformed frames (wrong unit, other dimensions or sensor_id than calibrated, NaN
/// taxels) are counted in the stage's bad_inputs; those with the wrong shape are dropped,
/// NaN taxels are filled. Dead, saturated and filled taxels are counted (accessors).
///
/// Ports: in `raw` (TactileFrame, raw counts), out `frames` (TactileFrame, Pa; same
/// sensor_id, dimensions, pitch and layout).
///
///   left_calib:
///     kind: TaxelCalibration
///     params: {calibration: calib/left.yaml, tare_frames: 200, drift_tau_s: 5}

#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "pipeline/metrics.h"
#include "pipeline/stage.h"
#include "stages/tactile/calibration_core.h"
#include "stages/tactile/calibration_file.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

struct TaxelCalibrationParams {
  std::string calibration;
  std::string pwl_file;
  int rows = 0;
  int cols = 0;
  double gain_pa_per_count = 1;
  int tare_frames = 100;
  double drift_tau_s = 5;
  double contact_threshold_sigma = 5;
  double noise_floor_counts = 0.5;
  double adc_min_counts = 0;
  double adc_max_counts = 4095;
  double crosstalk_ratio = 0;
  double saturation_pressure_pa = 0;
  bool detect_stuck = true;

  template <class V>
  void Visit(V& v) {
    v("calibration", calibration,
      "vtpipe taxel calibration file (YAML); empty: gain_pa_per_count everywhere, no crosstalk");
    v("pwl_file", pwl_file, "tactile_filters piecewise-linear YAML applied to every taxel");
    v("rows", rows, "taxel rows expected; 0: from the calibration file or the first frame")
        .NonNegative()
        .Satisfies("such that rows·cols <= " + std::to_string(kMaxTaxels) + " (a frame's capacity)",
                   [this](int r) { return static_cast<long long>(r) * cols <= kMaxTaxels; });
    v("cols", cols, "taxel columns expected; 0: from the calibration file or the first frame")
        .NonNegative()
        .Satisfies("0 exactly when rows is 0 (set rows and cols together, or neither)",
                   [this](int c) { return (rows == 0) == (c == 0); });
    v("gain_pa_per_count", gain_pa_per_count, "gain of every taxel when there is no calibration")
        .Satisfies("finite and non-zero", [](double g) { return std::isfinite(g) && g != 0; })
        .Satisfies("1 with a calibration file (the file holds the gains)",
                   [this](double g) { return calibration.empty() || g == 1; });
    v("tare_frames", tare_frames, "frames averaged for the baseline at start; 0: no tare")
        .InRange(0, 1'000'000);
    v("drift_tau_s", drift_tau_s, "time constant of the baseline drift follower; 0: off")
        .NonNegative();
    v("contact_threshold_sigma", contact_threshold_sigma,
      "a taxel is in contact (drift frozen) above this many noise standard deviations")
        .Positive();
    v("noise_floor_counts", noise_floor_counts, "smallest noise standard deviation assumed")
        .Positive();
    v("adc_min_counts", adc_min_counts, "lowest ADC reading (saturation for negative gains)")
        .Finite();
    v("adc_max_counts", adc_max_counts, "highest ADC reading (saturation)")
        .AboveField(adc_min_counts, "adc_min_counts");
    v("crosstalk_ratio", crosstalk_ratio,
      "coupling to each 4-neighbour when the calibration file has no crosstalk")
        .Satisfies("in [0, 0.25) (the coupling matrix must stay positive definite)",
                   [](double r) { return r >= 0 && r < 0.25; });
    v("saturation_pressure_pa", saturation_pressure_pa,
      "p_sat of an exponential saturation inverted on every taxel without a calibration "
      "file; 0: linear")
        .NonNegative()
        .Satisfies(
            "0 with a calibration file or a pwl_file (they hold the curves)",
            [this](double s) { return s == 0 || (calibration.empty() && pwl_file.empty()); });
    v("detect_stuck", detect_stuck, "mark taxels with zero variance during the tare dead");
  }
  TaxelCalibratorOptions Options() const;
};

class TaxelCalibration final : public StageOf<TaxelCalibration> {
 public:
  using Params = TaxelCalibrationParams;
  static constexpr std::string_view kKind = "TaxelCalibration";
  static constexpr std::string_view kDoc =
      "raw taxel counts to pressure: tare, drift tracking, gain, curves, dead taxels, crosstalk";

  explicit TaxelCalibration(const Params& p) : p_(p) {}
  /// Reads the files and builds the calibrator (when the dimensions are known).
  void Start() override;
  void Process() override;

  InputPort<TactileFrame> raw{*this, "raw"};
  OutputPort<TactileFrame> frames{*this, "frames"};

  /// The algorithm, or nullptr before the dimensions are known.
  const TaxelCalibrator* calibrator() const { return calibrator_.get(); }
  std::uint64_t frames_calibrated() const { return calibrated_.Get(); }
  std::uint64_t saturated_taxels() const { return saturated_.Get(); }
  std::uint64_t non_finite_taxels() const { return non_finite_.Get(); }
  std::uint64_t filled_taxels() const { return filled_.Get(); }
  std::uint64_t dead_taxels() const { return dead_.Get(); }

 private:
  void Build(int rows, int cols, std::uint32_t sensor_id);
  bool Accept(const TactileFrame& f);

  Params p_;
  std::optional<CalibrationData> file_;
  std::optional<PiecewiseLinear> shared_pwl_;
  std::unique_ptr<TaxelCalibrator> calibrator_;
  std::uint32_t sensor_id_ = 0;
  bool sensor_known_ = false;  // from the file, else from the first frame
  std::int64_t last_origin_ns_ = -1;
  Counter calibrated_;
  Counter saturated_;
  Counter non_finite_;
  Counter filled_;
  Counter dead_;
};

}  // namespace vtp
