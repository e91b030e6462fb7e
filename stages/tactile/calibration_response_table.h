#pragma once
/// @file
/// A response table fitted from a calibration session's uniform loads: the taxels' shared
/// inverse response as measured, instead of the exponential curve FitCalibration assumes.
///
/// FitCalibration's model (calibration_fit.h) is c = offset + drift·t + gain·R(q) with R
/// exponential. A sensor whose saturation has another shape (tanh, rational) leaves the
/// fit's R wrong at high loads, and no per-taxel gain can absorb that. The table keeps the
/// fit's per-taxel gain, offset, drift and crosstalk, and replaces R⁻¹ by a
/// piecewise-linear curve through one point per distinct uniform pressure p of the
/// recording: x̄ = mean over live taxels of (c − offset − drift·t)/gain (the fit's
/// linearised reading, Pa) against q̄ = mean of the coupled load p·UniformCouplingGain (1 +
/// ratio·neighbours, or the kernel), frames of the same pressure (loading and unloading) pooled. It
/// is extended below 0 and above the largest load along its end segments (to `extend_ratio` × the
/// largest x̄). The calibration file holds it as the shared `pwl` curve: no format change.

#include "stages/tactile/calibration_fit.h"

namespace vtp {

/// `fit` with each taxel's offset replaced by what a lab's tare gives: the mean of
/// (counts − drift·t) over the recording's leading zero-load frames (those before the first
/// load; the fit's offset where there are none, or the taxel is dead). A fit whose
/// response has the wrong shape biases its offsets (the exponential fit of a tanh sensor:
/// −11.7 counts on average, about 100 Pa), and a table measured from them is shifted by as
/// much against the pipeline's readings, which start from its tare. Measure the table
/// from these: FitResponseTable(recording, TareOffsets(recording, fit)).
CalibrationFit TareOffsets(const CalibrationRecording& recording, const CalibrationFit& fit);

/// The table for `fit` from `recording`'s uniform frames. Throws std::invalid_argument when
/// the recording has fewer than 2 distinct uniform pressures above 0 or the points are not
/// increasing.
PiecewiseLinear FitResponseTable(const CalibrationRecording& recording, const CalibrationFit& fit,
                                 double extend_ratio = 1.5);

/// ToCalibrationData(fit) with its shared response curve replaced by `table`.
CalibrationData ToCalibrationDataWithTable(const CalibrationFit& fit, const PiecewiseLinear& table,
                                           const CalibrationFitOptions& options = {});

}  // namespace vtp
