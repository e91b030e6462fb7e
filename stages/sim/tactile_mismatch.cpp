#include "stages/sim/tactile_mismatch.h"

#include <algorithm>
#include <cmath>

#include "pipeline/check.h"

namespace vtp {

bool ParseSaturationShape(std::string_view name, SaturationShape& out) {
  if (name == "exponential") {
    out = SaturationShape::kExponential;
  } else if (name == "rational") {
    out = SaturationShape::kRational;
  } else if (name == "tanh") {
    out = SaturationShape::kTanh;
  } else {
    return false;
  }
  return true;
}

TactileMismatchParams TactileMismatchParams::Lab() {
  TactileMismatchParams p;
  p.nonideal = "lab";
  p.saturation_shape = "tanh";
  p.hysteresis_ratio = 0.04;
  p.hysteresis_tau_s = 0.5;
  p.drift_walk_counts_per_sqrt_s = 0.2;
  p.drift_settle_counts = 15;
  p.drift_settle_tau_s = 300;
  p.area_spread = 0.1;
  p.thermal_offset_counts = 4;
  p.thermal_gain = 0.01;
  p.thermal_period_s = 600;
  p.coupling_far_ratio = 0.005;
  p.scan_ghost_decay = 0.4;
  return p;
}

bool TactileMismatchParams::AllOff() const {
  return saturation_shape == "exponential" && hysteresis_ratio == 0 &&
         drift_walk_counts_per_sqrt_s == 0 && drift_settle_counts == 0 && area_spread == 0 &&
         thermal_offset_counts == 0 && thermal_gain == 0 && coupling_far_ratio == 0 &&
         scan_ghost_decay == 0;
}

double TactileMismatchParams::FarWeightSum() {
  double sum = 0;
  for (int dr = -3; dr <= 3; ++dr) {
    for (int dc = -3; dc <= 3; ++dc) {
      const double d = std::hypot(dr, dc);
      if (d < 1.3 || d > 3.0 + 1e-9) continue;
      sum += std::pow(std::sqrt(2.0) / d, 3);
    }
  }
  return sum;
}

double TactileMismatchCalibration::Temperature(double t_s) const {
  const double w = 2 * M_PI / thermal_period_s;
  return 0.7 * std::sin(w * t_s + thermal_phase_rad[0]) +
         0.3 * std::sin(w / 0.37 * t_s + thermal_phase_rad[1]);
}

double TactileMismatchCalibration::Response(double pressure_pa, double p_sat) const {
  switch (shape) {
    case SaturationShape::kExponential:
      return p_sat * -std::expm1(-pressure_pa / p_sat);
    case SaturationShape::kRational:
      // Odd in P, like the others, so a negative (crosstalk-deconvolved) load stays sane.
      return pressure_pa / (1 + std::fabs(pressure_pa) / p_sat);
    case SaturationShape::kTanh:
      return p_sat * std::tanh(pressure_pa / p_sat);
  }
  return pressure_pa;
}

TactileMismatchCalibration DrawMismatch(const TactileMismatchParams& p, std::int64_t seed, int n) {
  TactileMismatchCalibration m;
  m.on = !p.AllOff();
  VTP_CHECK(ParseSaturationShape(p.saturation_shape, m.shape));
  m.hysteresis_ratio = p.hysteresis_ratio;
  m.hysteresis_tau_s = p.hysteresis_tau_s;
  m.walk_counts_per_sqrt_s = p.drift_walk_counts_per_sqrt_s;
  m.settle_tau_s = p.drift_settle_tau_s;
  m.thermal_offset_counts = p.thermal_offset_counts;
  m.thermal_gain = p.thermal_gain;
  m.thermal_period_s = p.thermal_period_s;
  m.far_ratio = p.coupling_far_ratio;
  m.ghost_decay = p.scan_ghost_decay;
  m.has_area = p.area_spread > 0;
  // A stream of its own, far from the calibration's and the noise's.
  Random random(static_cast<std::uint64_t>(seed) * 0x2545F4914F6CDD1DULL + 0x5851F42D4C957F2DULL);
  m.thermal_phase_rad[0] = 2 * M_PI * random.Uniform();
  m.thermal_phase_rad[1] = 2 * M_PI * random.Uniform();
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    m.area_side[k] = std::max(0.5, 1 - std::fabs(p.area_spread * random.Gaussian()));
    const double sign = random.Uniform() < 0.5 ? -1 : 1;
    m.settle_counts[k] = sign * p.drift_settle_counts * (0.5 + random.Uniform());
  }
  m.walk_seed = random.NextU64();
  return m;
}

void ApplyMismatchToPressure(const TactileMismatchCalibration& m, int rows, int cols, double t_s,
                             TactileMismatchState& state, std::span<double> pressure_pa,
                             std::span<double> scratch) {
  const int n = rows * cols;
  VTP_CHECK(pressure_pa.size() >= static_cast<std::size_t>(n));
  VTP_CHECK(scratch.size() >= static_cast<std::size_t>(n));
  const double dt_s = state.started ? std::max(0.0, t_s - state.last_t_s) : 0.0;
  if (!state.started) state.walk = Random(m.walk_seed);
  if (m.has_area) {
    std::copy(pressure_pa.begin(), pressure_pa.begin() + n, scratch.begin());
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        const auto i = static_cast<std::size_t>(r * cols + c);
        // Outside the array the field is taken as the taxel's own (no curvature there).
        const double up = r > 0 ? scratch[i - static_cast<std::size_t>(cols)] : scratch[i];
        const double down = r + 1 < rows ? scratch[i + static_cast<std::size_t>(cols)] : scratch[i];
        const double left = c > 0 ? scratch[i - 1] : scratch[i];
        const double right = c + 1 < cols ? scratch[i + 1] : scratch[i];
        const double laplacian = up + down + left + right - 4 * scratch[i];
        const double s = m.area_side[i];
        pressure_pa[i] = std::max(0.0, scratch[i] + (s * s - 1) / 24 * laplacian);
      }
    }
  }
  if (m.hysteresis_ratio > 0) {
    const double keep = std::exp(-dt_s / m.hysteresis_tau_s);
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const double p = pressure_pa[k];
      double& memory = state.memory_pa[k];
      memory = state.started ? std::max(p, p + (memory - p) * keep) : p;
      pressure_pa[k] = p + m.hysteresis_ratio * (memory - p);
    }
  }
  if (m.walk_counts_per_sqrt_s > 0 && dt_s > 0) {
    const double step = m.walk_counts_per_sqrt_s * std::sqrt(dt_s);
    for (int i = 0; i < n; ++i) {
      state.walk_counts[static_cast<std::size_t>(i)] += step * state.walk.Gaussian();
    }
  }
  state.started = true;
  state.last_t_s = std::max(state.last_t_s, t_s);
}

}  // namespace vtp
