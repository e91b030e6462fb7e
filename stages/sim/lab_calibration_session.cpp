#include "stages/sim/lab_calibration_session.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace vtp {
namespace {

class Recorder {
 public:
  Recorder(TactileSimModel& model, CalibrationRecording& rec) : model_(model), rec_(rec) {}

  /// Renders frames at `period` over [t0, t1); records those at or after `record_from`.
  /// `contact` null: uniform pressure `uniform_pa` on every taxel.
  void Span(double t0, double t1, double period, double record_from, int load_id, double uniform_pa,
            const IndenterContact* contact) {
    const int n = rec_.taxels();
    const auto nz = static_cast<std::size_t>(n);
    const double area = model_.geometry().pitch_m * model_.geometry().pitch_m;
    forces_.assign(nz, uniform_pa * area);
    for (double t = t0; t < t1 - 1e-12; t += period) {
      if (contact != nullptr) {
        model_.RenderContacts(t, std::span<const IndenterContact>(contact, 1), frame_, truth_);
      } else {
        model_.RenderTaxelForces(t, forces_, frame_);
      }
      if (t + 1e-12 < record_from) continue;
      CalibrationSample s;
      s.load_id = load_id;
      s.t_s = t;
      s.pressure_pa.resize(nz);
      const std::span<const double> f = model_.TaxelForces();
      for (std::size_t i = 0; i < nz; ++i) s.pressure_pa[i] = f[i] / area;
      if (contact == nullptr) std::fill(s.pressure_pa.begin(), s.pressure_pa.end(), uniform_pa);
      s.raw_counts.assign(frame_.values.begin(), frame_.values.begin() + n);
      rec_.samples.push_back(std::move(s));
    }
  }

 private:
  TactileSimModel& model_;
  CalibrationRecording& rec_;
  std::vector<double> forces_;
  TactileFrame frame_;
  ContactTruth truth_;
};

}  // namespace

CalibrationRecording RecordLabCalibration(TactileSimModel& model,
                                          const LabCalibrationSession& session) {
  const TactileSimCalibration& cal = model.TrueCalibration();
  CalibrationRecording rec;
  rec.sensor_id = static_cast<std::uint32_t>(model.params().sensor_id);
  rec.rows = cal.rows;
  rec.cols = cal.cols;
  rec.wraps_columns = cal.wraps_columns;
  rec.inverted = cal.inverted;
  Recorder recorder(model, rec);
  const double dt = session.frame_period_s;
  double t = 0;
  int load_id = 0;
  recorder.Span(t, t + session.zero_s, dt, t, load_id++, 0, nullptr);
  t += session.zero_s;
  // Up, then down: level k of 2·levels steps.
  for (int step = 1; step <= 2 * session.levels; ++step) {
    const int level = step <= session.levels ? step : 2 * session.levels - step;
    const double p = session.max_pa * level / std::max(session.levels, 1);
    recorder.Span(t, t + session.level_hold_s, dt, t + 0.5 * session.level_hold_s, load_id++, p,
                  nullptr);
    t += session.level_hold_s;
  }
  const TaxelGeometry& g = model.geometry();
  const int grid = std::max(session.punch_grid, 1);
  for (const double force_n : session.punch_forces_n) {
    for (int gy = 0; gy < grid; ++gy) {
      for (int gx = 0; gx < grid; ++gx) {
        IndenterContact punch;
        punch.shape = IndenterShape::kPunch;
        punch.force_n = force_n;
        // Spread over the array, a punch radius in from its edges.
        const double span_x = (g.cols - 1) * g.pitch_m - 2 * session.punch_radius_m;
        const double span_y = (g.rows - 1) * g.pitch_m - 2 * session.punch_radius_m;
        punch.x_m = session.punch_radius_m + (grid > 1 ? span_x * gx / (grid - 1) : 0.5 * span_x);
        punch.y_m = session.punch_radius_m + (grid > 1 ? span_y * gy / (grid - 1) : 0.5 * span_y);
        recorder.Span(t, t + session.press_hold_s, dt, t + 0.5 * session.press_hold_s, load_id++, 0,
                      &punch);
        t += session.press_hold_s;
        // Zero load again, recorded once the release has settled (as the holds are): a
        // hysteretic sensor reads high just after unloading.
        recorder.Span(t, t + session.press_rest_s, dt, t + 0.5 * session.press_rest_s, load_id++, 0,
                      nullptr);
        t += session.press_rest_s;
      }
    }
  }
  return rec;
}

}  // namespace vtp
