#pragma once
/// @file
/// The tactile accuracy sweep (bench/accuracy_sweep, tests/stages/tactile/accuracy_sweep_*):
/// static contacts (spheres, lines, flat punches of several sizes, forces and positions)
/// and slips (speeds, step and ramp onsets) through the chain the accuracy tests use —
/// TactileSimModel → TaxelCalibrator → ContactFeatureExtractor (→ ShearSlipTracker) —
/// each compared with the simulator's truth, under one of these calibrations:
///   oracle          the default sensor, calibrated with its TRUE calibration
///                   (TrueCalibrationFit): the best case
///   fitted          the default sensor (it follows the fit's model), calibrated by
///                   `vtpipe calibrate`'s code on a lab session through it
///   mismatch        the sensor with model-mismatch non-idealities (nonideal: lab unless
///                   given), calibrated the same way
///   mismatch+table  as mismatch, the fit's exponential response replaced by the table
///                   fitted from the session's uniform loads (calibration_response_table.h)
///   mismatch+kernel, mismatch+table+kernel
///                   as mismatch, mismatch+table, the crosstalk fitted as a kernel of
///                   radius 3 pitches (`vtpipe calibrate --crosstalk-kernel 3`) instead of
///                   the 4-neighbour ratio (KernelConditions)
///   mismatch+monotone, mismatch+monotone+kernel
///                   as mismatch, mismatch+kernel, the fit's response a flexible monotone
///                   curve fitted with the rest instead of the exponential
///                   (`vtpipe calibrate --response-shape monotone`; MonotoneConditions)
/// A fitted calibration goes the way a lab's does: the session (lab_calibration_session.h)
/// is written as the CSV `vtpipe calibrate --csv` reads, read back with its reader, fitted
/// with FitCalibration at the CLI's default options, written as the calibration file and
/// read back with ReadCalibrationFile: the file the pipeline loads.

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "stages/sim/tactile_sim_params.h"
#include "stages/tactile/calibration_file.h"
#include "stages/tactile/shear_slip.h"

namespace vtp::sweep {

enum class Calibration {
  kOracle,
  kFitted,
  kFittedTable,
  kFittedKernel,
  kFittedTableKernel,
  kFittedMonotone,        ///< the fit's response a monotone curve (--response-shape monotone)
  kFittedMonotoneKernel,  ///< and the crosstalk a kernel
};

/// The crosstalk kernel's radius of the kernel calibrations (pitches).
inline constexpr double kKernelRadiusPitches = 3;

/// One sensor condition: which non-idealities, which calibration.
struct Condition {
  std::string name;
  TactileMismatchParams mismatch;  ///< all off: the default sensor
  double scan_ghost_ratio = 0;     ///< the lab preset adds a 2 % ghost
  Calibration calibration = Calibration::kOracle;
};

/// oracle, fitted, mismatch, mismatch+table, as above (the lab preset for mismatch).
std::vector<Condition> StandardConditions();
/// mismatch+kernel, mismatch+table+kernel (the lab preset).
std::vector<Condition> KernelConditions();
/// mismatch+monotone, mismatch+monotone+kernel (the lab preset).
std::vector<Condition> MonotoneConditions();
/// The lab preset's mismatch with every effect but `keep` switched off ("" : none kept);
/// `keep` one of the names EffectNames() lists.
Condition LabWithOnly(const std::string& keep, Calibration calibration);
/// The lab preset with only `drop` switched off.
Condition LabWithout(const std::string& drop, Calibration calibration);
/// The lab preset with the effects `drop` (names of EffectNames()) switched off, the rest
/// at the preset's values; throws std::invalid_argument naming an unknown effect.
Condition LabWithoutThese(const std::vector<std::string>& drop, Calibration calibration);
std::vector<std::string> EffectNames();
/// EffectNames() in two groups: those that keep no state between frames (saturation
/// shape, area spread, far coupling, scan ghost) and those that do (hysteresis, drift
/// walk, drift settle, thermal).
std::vector<std::string> MemorylessEffectNames();
std::vector<std::string> HistoryEffectNames();

/// A directory for a test's session CSVs and calibration files: `name` and the process
/// id under the temporary directory, created at once, removed with its files on
/// destruction.
class WorkDirectory {
 public:
  explicit WorkDirectory(const std::string& name);
  ~WorkDirectory();
  WorkDirectory(const WorkDirectory&) = delete;
  WorkDirectory& operator=(const WorkDirectory&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// The simulator's parameters of sensor `seed` under `c` (16 × 16, 5 mm, 1.9 kHz).
TactileSimParams SensorParams(const Condition& c, std::int64_t seed);

/// The calibration file for sensor `seed` under `c` (see the file comment); `work_dir`
/// holds the CSV and calibration files (a lab's paths). The fit's report on stdout when
/// `verbose`.
CalibrationData Calibrate(const Condition& c, std::int64_t seed, const std::string& work_dir,
                          bool verbose = false);

/// How a slip trial's reported centroid followed the slide from its true onset (frame 0:
/// the first frame at or after it), the figures its detection rests on.
struct SlipFollow {
  static constexpr int kFirstFrames = 10;    ///< the frames a 5 mm/s step has for 5 ms
  static constexpr int kLongFrames = 64;     ///< the long run: the steady gain
  static constexpr int kMeasureFrames = 16;  ///< frames with the tracker's measure kept
  /// The slope of the centroid's displacement along the true direction over the first
  /// kFirstFrames (kLongFrames) frames, anchored at its mean over the 64 frames before the
  /// onset (the onset test's broken line at the true onset), over the true speed.
  double gain_first = std::nan("");
  double gain_long = std::nan("");
  /// The centroid's noise per frame over the 64 frames before the onset, from second
  /// differences (as SlipSignificance's σ), the mean of both axes' (m).
  double noise_m = std::nan("");
  /// ShearSlipTracker::start_measure at frames 0..kMeasureFrames-1 (a SLIP starts above
  /// 1; 0 once it has started).
  std::array<double, kMeasureFrames> measure{};
};

/// Errors against truth, one entry per measured frame (or trial).
struct Samples {
  std::vector<double> centroid_pitch, force_percent, orientation_deg;
  /// Per centroid/force entry: shape (0 sphere, 1 line, 2 punch) · 1000 + size index · 100
  /// + force index · 10 + position; per orientation entry the same.
  std::vector<int> static_tag, orientation_tag;
  int frames = 0;
  int missed = 0;        ///< frames with no contact reported
  int cases = 0;         ///< static cases measured
  int out_of_range = 0;  ///< static cases beyond the calibrated range (not in the above)
  /// Per slip trial: speed index · 10 + ramp (1) / step (0); its latency (NaN: missed)
  /// and the false SlipStarted events it reported (outside its true interval).
  std::vector<int> slip_tag;
  std::vector<double> slip_latency_ms;
  std::vector<int> slip_false;
  std::vector<SlipFollow> slip_follow;         ///< per slip trial
  std::vector<double> latency_ms;              ///< slip trials at >= 5 mm/s
  std::vector<double> latency_slow_ms;         ///< slip trials below 5 mm/s
  int true_slips = 0, recalled = 0;            ///< true slip intervals; those detected
  int slow_true_slips = 0, slow_recalled = 0;  ///< of them, below 5 mm/s
  int reported = 0, correct = 0;               ///< SlipStarted events; those inside a true interval
  int hold_false_slips = 0;                    ///< over the 60 s holds
  std::vector<int> hold_false_each;            ///< per hold, in the order run
  std::vector<double> hold_false_at_s;         ///< each false start's time in its hold
  /// The largest slip measure against its limit (ShearSlipTracker::start_measure) over the
  /// holds' frames: a SLIP starts above 1, so the margin the holds keep.
  double hold_peak_measure = 0;
  std::vector<double> hold_peak_each;  ///< the same per hold, in the order run
  double hold_s = 0;
  void Append(const Samples& o);
  /// Latency (ms) of the slip trial with `tag` (speed index · 10 + ramp), NaN if missed
  /// or not run.
  double LatencyMs(int tag) const;
  /// The SlipFollow of the slip trial with `tag`; throws std::out_of_range if not run.
  const SlipFollow& Follow(int tag) const;
};

struct Grid {
  std::vector<double> sizes_m = {0.002, 0.004, 0.008, 0.015};
  std::vector<double> forces_n = {0.1, 0.3, 1, 2, 5};
  int positions = 3;  ///< interior, edge, corner (the first `positions` of them)
  int frames = 10;    ///< measured frames per static case
  std::vector<double> slip_speeds_m_s = {0.002, 0.005, 0.01, 0.02, 0.05};
  bool ramp_onsets = true;  ///< step and ramp onsets (else step only)
  double hold_s = 60;       ///< static hold for false slips (0: none)
  /// Holds per sensor at placements [hold_first_placement, hold_placements): each another
  /// position and start time (placement 0 the sweep's, drawn after the slip trials';
  /// 1 the same stream from its start; k >= 2 a stream of its own).
  int hold_placements = 1;
  int hold_first_placement = 0;
  bool slip_trials = true;  ///< false: the holds alone
  /// >= 0: the slip trial with this tag alone (Samples::slip_tag; the others' placements
  /// still drawn, so it is the same trial as in the whole grid).
  int only_slip_tag = -1;
  bool trace_holds = false;  ///< print the last frames at each false start in a hold
  double slip_noise_k = 0;   ///< ShearSlip's slip_noise_k (0: the paper's dr rule)
  double slip_min_speed_m_s = ShearSlipParams{}.slip_min_speed_m_s;  ///< with slip_noise_k
  std::string slip_noise_test = ShearSlipParams{}.slip_noise_test;   ///< windows or onset
  bool centroid_above_break = false;  ///< slip trials: ContactFeatures' centroid_above_break
  bool centroid_above_make = false;   ///< slip trials: ContactFeatures' centroid_above_make
  /// The largest true taxel pressure of an in-range case: the session's highest load.
  double calibrated_max_pa = 40e3;
};

/// Static cases (every shape × size × force × position) on sensor `seed`.
Samples MeasureStatic(const Condition& c, const CalibrationData& cal, std::int64_t seed,
                      const Grid& grid);
/// Slip trials (every speed × onset kind) on sensor `seed`, and the static hold.
Samples MeasureSlip(const Condition& c, const CalibrationData& cal, std::int64_t seed,
                    const Grid& grid);

/// The q-quantile (0..1) of `v` by linear interpolation; NaN when empty.
double Quantile(std::vector<double> v, double q);

}  // namespace vtp::sweep
