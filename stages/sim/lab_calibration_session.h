#pragma once
/// @file
/// A calibration session as a lab records one, through the simulated sensor itself
/// (TactileSimModel: every non-ideality, the model-mismatch ones and their history
/// included), for `vtpipe calibrate`.
///
/// On one clock, in order:
///  1. zero load, `zero_s` (frames every `frame_period_s`);
///  2. a pressure bladder over the whole array: `levels` uniform steps up to `max_pa` and
///     back down (unloading: hysteresis shows), each held `level_hold_s`, recorded over
///     its second half (after the step settles);
///  3. a flat punch (radius `punch_radius_m`) pressed at `punch_forces_n` on a grid of
///     `punch_grid` × `punch_grid` positions over the array, each press held
///     `press_hold_s` (recorded over its second half) and released for `press_rest_s`
///     (recorded over its second half: zero load between presses, once the release settled).
/// Each recorded frame carries the known true pressure on every taxel: the bladder's, or
/// the punch's integrated over each taxel's square (what the lab computes from the punch's
/// geometry, force and position). Rendered with RenderTaxelForces/RenderContacts, so the
/// frames are what the sensor reads, not a forward model of the fit's form.

#include <vector>

#include "stages/sim/tactile_sim_model.h"
#include "stages/tactile/calibration_fit.h"

namespace vtp {

struct LabCalibrationSession {
  double frame_period_s = 0.05;  ///< 20 Hz recording
  double zero_s = 2.0;
  int levels = 16;
  double max_pa = 40e3;
  double level_hold_s = 1.0;
  double punch_radius_m = 0.006;
  std::vector<double> punch_forces_n = {0.5, 1.5, 3.0};
  int punch_grid = 3;
  double press_hold_s = 0.6;
  double press_rest_s = 0.6;
};

/// Records the session from `model` (its clock starts at 0; the model keeps its state).
CalibrationRecording RecordLabCalibration(TactileSimModel& model,
                                          const LabCalibrationSession& session = {});

}  // namespace vtp
