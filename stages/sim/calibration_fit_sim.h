#pragma once
/// @file
/// A calibration session recorded from TactileSim (`vtpipe calibrate --sim`): uniform
/// pressure steps over the whole array, then indenter presses from the model's own motion
/// script, each frame with its known true pressure field.
///
/// The model renders indenters only, so uniform frames go through the model's true
/// calibration with the simulator's own forward function (RenderRawCounts: crosstalk,
/// nonlinearity, gain, offset, drift, noise, ADC, faults), on one clock with the presses.
/// Header-only: vtp::sim sits above vtp::tactile, and its users (the CLI, tests) link both.

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "stages/sim/random.h"
#include "stages/sim/tactile_sim_model.h"
#include "stages/tactile/calibration_fit.h"

namespace vtp {

struct SimCalibrationSession {
  int uniform_levels = 8;          ///< uniform steps above zero (plus one unloaded level)
  double uniform_max_pa = 40e3;    ///< the highest uniform pressure
  int frames_per_level = 20;       ///< frames recorded at each level
  double level_hold_s = 1.0;       ///< time at each level (frames spread over it)
  int press_frames = 400;          ///< indenter frames, after the uniform steps
  double press_duration_s = 20.0;  ///< time over which they are spread
  std::uint64_t noise_seed = 7;    ///< noise of the uniform frames
};

/// Records the session from `model` (which keeps its own noise stream for the presses).
inline CalibrationRecording RecordSimCalibration(TactileSimModel& model,
                                                 const SimCalibrationSession& session) {
  const TactileSimCalibration& cal = model.TrueCalibration();
  const int n = cal.size();
  const auto nz = static_cast<std::size_t>(n);
  CalibrationRecording rec;
  rec.sensor_id = static_cast<std::uint32_t>(model.params().sensor_id);
  rec.rows = cal.rows;
  rec.cols = cal.cols;
  rec.wraps_columns = cal.wraps_columns;
  rec.inverted = cal.inverted;

  Random noise(session.noise_seed);
  std::vector<double> scratch(nz);
  double t_s = 0;
  for (int level = 0; level <= session.uniform_levels; ++level) {
    const double p =
        session.uniform_levels > 0 ? session.uniform_max_pa * level / session.uniform_levels : 0.0;
    for (int k = 0; k < session.frames_per_level; ++k) {
      CalibrationSample s;
      s.load_id = level;
      s.t_s = t_s + session.level_hold_s * k / std::max(session.frames_per_level, 1);
      s.pressure_pa.assign(nz, p);
      s.raw_counts.resize(nz);
      RenderRawCounts(cal, s.pressure_pa, s.t_s, noise, scratch, s.raw_counts);
      rec.samples.push_back(std::move(s));
    }
    t_s += session.level_hold_s;
  }
  TactileFrame frame;
  ContactTruth truth;
  const double area_m2 = cal.pitch_m * cal.pitch_m;
  for (int k = 0; k < session.press_frames; ++k) {
    CalibrationSample s;
    s.load_id = session.uniform_levels + 1 + k;
    s.t_s = t_s + session.press_duration_s * k / std::max(session.press_frames, 1);
    model.Render(s.t_s, frame, truth);
    const std::span<const double> force_n = model.TaxelForces();
    s.pressure_pa.resize(nz);
    for (std::size_t i = 0; i < nz; ++i) s.pressure_pa[i] = force_n[i] / area_m2;
    s.raw_counts.assign(frame.values.begin(), frame.values.begin() + n);
    rec.samples.push_back(std::move(s));
  }
  return rec;
}

/// The true calibration of `cal` in the fit's terms (gain in counts per Pa).
inline CalibrationFit TrueCalibrationFit(const TactileSimCalibration& cal) {
  CalibrationFit fit;
  fit.rows = cal.rows;
  fit.cols = cal.cols;
  fit.wraps_columns = cal.wraps_columns;
  fit.inverted = cal.inverted;
  const auto nz = static_cast<std::size_t>(cal.size());
  fit.gain_counts_per_pa.resize(nz);
  fit.offset_counts.resize(nz);
  fit.drift_counts_per_s.resize(nz);
  for (std::size_t i = 0; i < nz; ++i) {
    fit.gain_counts_per_pa[i] = cal.gain[i] * cal.counts_per_n * cal.pitch_m * cal.pitch_m;
    fit.offset_counts[i] = cal.offset_counts[i];
    fit.drift_counts_per_s[i] = cal.drift_counts_per_s[i];
  }
  fit.coupling_ratio = cal.coupling_ratio;
  fit.scan_ghost_ratio = cal.scan_ghost_ratio;
  fit.saturation_pressure_pa = cal.saturation_pressure_pa;
  for (int k = 0; k < cal.dead_count; ++k)
    fit.dead.push_back(cal.dead_taxels[static_cast<std::size_t>(k)]);
  for (int k = 0; k < cal.stuck_count; ++k)
    fit.dead.push_back(cal.stuck_taxels[static_cast<std::size_t>(k)]);
  std::sort(fit.dead.begin(), fit.dead.end());
  return fit;
}

}  // namespace vtp
