#pragma once
/// @file
/// The CSV form of a calibration recording (`vtpipe calibrate --csv`).
///
/// Recording file, one frame per line:
///   # comments and blank lines are skipped; an optional header line starts with load_id
///   load_id,t_s,known_kind,known_value,taxel_0,...,taxel_{N-1}
///   0,0.0,uniform,0,101,99,...
///   3,2.5,uniform,15000,1602,1588,...
///   9,8.1,field,1,130,412,...
/// - load_id: integer naming the known load; frames of one load share it.
/// - t_s: seconds since the start of the recording (drives the drift fit).
/// - known_kind `uniform`: every taxel carries known_value Pa.
///   known_kind `field`: the true per-taxel pressure is known_value × the row of the
///   companion pressure file whose load_id is this frame's.
/// - taxel_k: raw counts of taxel k, row-major (k = row·cols + col), N = rows·cols.
/// Companion pressure file (needed when any frame is `field`):
///   load_id,p_0,...,p_{N-1}        # Pa, row-major; optional header, comments as above
///
/// Every problem (unreadable file, wrong column count, bad number, NaN, unknown kind,
/// a field load missing from the companion file, a duplicated companion load) is a
/// ConfigError "file:line: problem".

#include <string>

#include "stages/tactile/calibration_fit.h"

namespace vtp {

/// Reads a recording of a rows × cols array. `pressure_path` may be empty when every
/// frame is uniform. Throws ConfigError (field "csv") "file:line: problem".
CalibrationRecording ReadCalibrationCsv(const std::string& path, const std::string& pressure_path,
                                        int rows, int cols);

/// Writes `recording` in that form: frames whose pressure is the same on every taxel as
/// `uniform`, the others as `field` with value 1 and their pressure in `pressure_path`.
/// Throws ConfigError when a file cannot be written.
void WriteCalibrationCsv(const std::string& path, const std::string& pressure_path,
                         const CalibrationRecording& recording);

}  // namespace vtp
