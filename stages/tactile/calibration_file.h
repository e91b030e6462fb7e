#pragma once
/// @file
/// The vtpipe taxel calibration file: one sensor's per-taxel response, versioned YAML.
///
///   format: vtpipe-taxel-calibration
///   version: 1
///   sensor_id: 3                    # must match TactileFrame::sensor_id
///   rows: 2
///   cols: 3
///   gain_pa_per_count: 25           # one number for every taxel, or one per taxel:
///   # gain_pa_per_count:           #   rows lists of cols numbers (or rows·cols numbers)
///   #   - [25, 25.5, 24.8]
///   #   - [25.1, 25, 24.9]
///   offset_counts: 100              # unloaded reading; the baseline when tare is off
///   pwl: {0: 0, 400: 9000, 800: 30000}   # optional response curve for every taxel, or
///   # pwl: [{0: 0, 400: 9000}, ~, ...]   #   one per taxel, row-major (~: none)
///   dead: [[0, 2]]                  # optional [row, col] of taxels known dead
///   crosstalk: {ratio: 0.03}        # optional: C = I + ratio·(4-neighbour adjacency), or
///   # crosstalk: {triplets: [[0, 1, 0.03], [0, 3, 0.02]]}  # [i, j, c_ij], i = row·cols+col
///   # crosstalk: {symmetric: false, triplets: [[1, 0, 0.03], ...]}  # C_ij alone: taxel i
///   #   reads c × taxel j (a scanned array's ghosting); C must be nonsingular
///   # crosstalk: {kernel: [[0, -1, 0.05], [0, 1, 0.03], [1, 1, 0.005], ...]}  # a coupling
///   #   kernel [drow, dcol, c]: every taxel (r, q) reads c × taxel (r + drow, q + dcol)'s
///   #   pressure where that taxel is on the array (one coefficient per offset, any sign
///   #   pattern: distance-dependent and one-sided coupling); Σ|c| < 1, C nonsingular
///
/// A taxel's pressure is pwl(gain·(counts − baseline)) with pwl the identity when absent
/// (so gain is Pa per count without a curve, and counts-to-curve-input with one); then
/// crosstalk is removed by solving C·p_true = p (see crosstalk.h). A PWL map is the
/// tactile_filters form: `input: value` pairs, inputs strictly increasing, at least two.
///
/// Every problem (unreadable file, YAML syntax, unknown or missing key, wrong count of
/// taxels, non-monotonic or non-finite breakpoints, NaN, index out of range) is a
/// ConfigError "file:line:column: problem", the position from the YAML node.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "stages/tactile/crosstalk.h"
#include "stages/tactile/piecewise_linear.h"

namespace vtp {

inline constexpr std::string_view kCalibrationFormat = "vtpipe-taxel-calibration";
inline constexpr int kCalibrationVersion = 1;

/// One offset of a coupling kernel: taxel (r, c) reads `value` × taxel (r + drow, c + dcol).
struct CouplingKernelTap {
  int drow = 0;
  int dcol = 0;
  double value = 0;
  bool operator==(const CouplingKernelTap&) const = default;
};

/// C's entries of a kernel on a rows × cols array: row by row, each tap at (r + drow,
/// c + dcol); off the array, zero and (wrapped) self taps skipped. With `wrap_columns`
/// (a cylinder) the columns wrap, and taps that land on one taxel are summed.
std::vector<CouplingEntry> KernelEntries(int rows, int cols, bool wrap_columns,
                                         const std::vector<CouplingKernelTap>& taps);

/// The contents of a calibration file; per-taxel vectors are row-major, rows·cols long.
struct CalibrationData {
  std::uint32_t sensor_id = 0;
  int rows = 0;
  int cols = 0;
  std::vector<double> gain_pa_per_count;  ///< rows·cols
  std::vector<double> offset_counts;      ///< rows·cols
  /// Empty: no curve. One: shared by every taxel. rows·cols: per taxel (nullopt: none).
  std::vector<std::optional<PiecewiseLinear>> pwl;
  std::vector<int> dead;  ///< taxel indices row·cols + col, ascending
  double crosstalk_ratio = 0;
  std::vector<CouplingEntry> crosstalk_triplets;  ///< used instead of the ratio if any
  /// Each triplet stands for C_ij and C_ji (the default), else for C_ij alone.
  bool crosstalk_symmetric = true;
  /// A coupling kernel, used instead of the ratio and triplets if any (a file has one of
  /// the three): C_ij = value for j = i + (drow, dcol) on the array.
  std::vector<CouplingKernelTap> crosstalk_kernel;

  int taxels() const { return rows * cols; }
  bool has_crosstalk() const {
    return crosstalk_ratio != 0 || !crosstalk_triplets.empty() || !crosstalk_kernel.empty();
  }
  /// The coupling matrix C this file describes (I when it has no crosstalk).
  CouplingMatrix Coupling() const;
  bool operator==(const CalibrationData&) const = default;
};

/// Gain 1 Pa per count, offset 0, no curve, no dead taxels, no crosstalk.
CalibrationData IdentityCalibration(int rows, int cols, std::uint32_t sensor_id = 0);

/// Reads a calibration file. Throws ConfigError (field `field`) "path:line:col: problem".
CalibrationData ReadCalibrationFile(const std::string& path,
                                    const std::string& field = "calibration");

/// Writes `data` so that ReadCalibrationFile gives it back exactly (each number in the
/// shortest form that reads back to the same double, or float for curves). Throws
/// ConfigError when the file cannot be written or `data` is inconsistent (sizes, curves,
/// non-finite values).
void WriteCalibrationFile(const std::string& path, const CalibrationData& data);

/// Reads a tactile_filters piecewise-linear file (a YAML map `raw: value`).
/// Throws ConfigError (field `field`) "path:line:col: problem".
PiecewiseLinear ReadTactileFiltersPwl(const std::string& path,
                                      const std::string& field = "pwl_file");

}  // namespace vtp
