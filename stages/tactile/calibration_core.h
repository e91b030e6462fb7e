#pragma once
/// @file
/// TaxelCalibrator: the pure algorithm of the TaxelCalibration stage, raw ADC counts to
/// per-taxel pressure, on spans of any size (a 64 × 64 array works; it needs no frame).
///
/// Per frame, for taxel i with baseline bᵢ (counts) and gain gᵢ:
///  1. d = counts − bᵢ; pᵢ = pwlᵢ(gᵢ·d) (pwl the identity when the taxel has none).
///  2. Dead taxels (from the file, or stuck with zero variance during the tare), NaN taxels
///     and taxels saturated at the ADC limit in the loaded direction are replaced by the
///     least-squares quadratic through their 8 neighbours (the neighbours' mean on the
///     array's edge or next to another invalid taxel); a
///     saturated taxel keeps its own value when that is larger (its reading is a lower
///     bound on the load).
///  3. Crosstalk: p_true solves C·p_true = p (CrosstalkSolver), when the file has coupling;
///     dead taxels are then filled again, from their deconvolved neighbours (step 2's fill
///     came from the coupled field, and only served the solve).
///  4. Drift (BaselineDrift, calibration_drift.h): bᵢ follows a level and a rate with time
///     constant τ, except where the taxel or one of its 8-neighbours is in contact
///     (sign(gᵢ)·d above k·σᵢ, σᵢ the noise measured during the tare): there it is
///     extrapolated with the rate learned before, and on the faint rim next to a contact
///     corrected by the drift rate fitted during the hold, so a held contact is never
///     tared away and unloaded rim taxels do not drift into it. Invalid taxels keep their
///     baseline. A load that builds up over much more than τ is indistinguishable from
///     drift and is followed.
/// Before that, the first `tare_frames` frames set bᵢ (their mean) and σᵢ (their standard
/// deviation, at least `noise_floor_counts`); those frames give no output. With
/// tare_frames = 0 the baseline starts at the file's offset_counts.
///
/// Everything is allocated in the constructor; Calibrate does not allocate.

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "stages/tactile/calibration_drift.h"
#include "stages/tactile/calibration_file.h"
#include "stages/tactile/crosstalk.h"
#include "stages/tactile/piecewise_linear.h"

namespace vtp {

struct TaxelCalibratorOptions {
  int tare_frames = 100;               ///< frames averaged for the baseline; 0: no tare
  double drift_tau_s = 5;              ///< baseline follower time constant; 0: no drift tracking
  double contact_threshold_sigma = 5;  ///< contact when the load exceeds this many noise stds
  double noise_floor_counts = 0.5;     ///< smallest noise std assumed (noiseless sources)
  double adc_min_counts = 0;           ///< ADC range: a reading at the limit in the
  double adc_max_counts = 4095;        ///<   loaded direction is saturated
  bool detect_stuck = true;            ///< zero variance during the tare marks a taxel dead
};

/// What the last frame held.
struct CalibrationReport {
  int saturated = 0;   ///< taxels at the ADC limit in the loaded direction
  int non_finite = 0;  ///< NaN or infinite readings
  int dead = 0;        ///< taxels known dead (file, or stuck during the tare)
  int filled = 0;      ///< taxels replaced from their neighbours (dead, NaN, saturated)
  int in_contact = 0;  ///< taxels above their contact threshold
};

enum class CalibrationStatus {
  kCalibrated,  ///< the output holds pressure
  kTaring,      ///< frame used for the tare (or skipped: it had NaN); no output
  kWrongSize,   ///< spans differ from rows·cols; nothing done
};

class TaxelCalibrator {
 public:
  /// Throws std::invalid_argument when `data` is inconsistent or its crosstalk matrix is
  /// not positive definite (symmetric) or singular (not symmetric).
  TaxelCalibrator(const CalibrationData& data, const TaxelCalibratorOptions& options);

  /// Calibrates one frame: `raw_counts` and `pressure_pa` hold rows·cols values, row-major.
  /// `dt_s` is the time since the previous frame (drives the drift follower).
  CalibrationStatus Calibrate(std::span<const float> raw_counts, double dt_s,
                              std::span<float> pressure_pa);

  /// Forgets the tare (and taxels found stuck) and starts taring again.
  void ResetTare();

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  int taxels() const { return n_; }
  bool tared() const { return tare_done_; }
  bool has_crosstalk() const { return crosstalk_.has_value(); }
  const CalibrationReport& last_report() const { return report_; }
  std::span<const double> baseline_counts() const { return drift_.level_counts(); }
  /// Drift rate per taxel learned by the baseline follower (counts/s).
  std::span<const double> drift_rate_counts_per_s() const { return drift_.rate_counts_per_s(); }
  /// Noise standard deviation per taxel, from the tare (at least the floor).
  std::span<const float> noise_counts() const { return noise_; }
  /// Dead taxels (file and stuck), ascending.
  std::span<const int> dead_taxels() const { return dead_; }
  /// 1 where the drift follower was frozen in the last frame.
  std::span<const std::uint8_t> frozen() const { return frozen_; }

 private:
  void Tare(std::span<const float> raw_counts);
  void FinishTare();
  void MarkDead(int i);
  void Dilate();
  float NeighbourMean(std::span<const float> p, int i) const;
  float NeighbourFill(std::span<const float> p, int i) const;

  TaxelCalibratorOptions options_;
  int rows_ = 0;
  int cols_ = 0;
  int n_ = 0;

  // Per-taxel constants.
  std::vector<float> gain_;
  std::vector<float> sign_;        // sign of the gain: the loaded direction
  std::vector<float> valid_low_;   // a reading is valid in (low, high): the ADC limit
  std::vector<float> valid_high_;  //   in the loaded direction excluded, and ±∞
  std::vector<double> offset_;     // the baseline before a tare
  std::vector<int> pwl_begin_;     // into pwl_x_/pwl_y_; pwl_size_ 0: identity
  std::vector<int> pwl_size_;
  std::vector<float> pwl_x_;
  std::vector<float> pwl_y_;
  bool any_pwl_ = false;
  bool shared_pwl_ = false;         // one curve for every taxel
  PiecewiseLinearIndex pwl_index_;  // the shared curve's breakpoint lookup
  std::vector<int> file_dead_;

  // Tare.
  bool tare_done_ = false;
  int tare_count_ = 0;
  std::vector<float> tare_first_;  // first reading: sums are taken about it
  std::vector<double> tare_sum_;
  std::vector<double> tare_sum_sq_;

  // State.
  std::vector<double> baseline_;  // from the tare (or the file): where the drift starts
  BaselineDrift drift_;
  std::vector<float> noise_;
  std::vector<float> threshold_;       // contact_threshold_sigma · noise
  std::vector<int> dead_;              // capacity n
  std::vector<std::uint8_t> invalid_;  // dead, or bad in this frame
  std::vector<int> bad_;               // bad in this frame; capacity n
  std::vector<std::uint8_t> contact_;
  std::vector<std::uint8_t> row_dilated_;
  std::vector<std::uint8_t> frozen_;
  std::vector<float> work_;  // pressure before crosstalk
  std::optional<CrosstalkSolver> crosstalk_;
  CalibrationReport report_;
};

}  // namespace vtp
