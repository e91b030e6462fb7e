#include "stages/tactile/calibration_response_table.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace vtp {
namespace {

bool IsUniform(const CalibrationSample& s) {
  if (s.pressure_pa.empty()) return false;
  return std::all_of(s.pressure_pa.begin(), s.pressure_pa.end(),
                     [&](double p) { return p == s.pressure_pa.front(); });
}

}  // namespace

CalibrationFit TareOffsets(const CalibrationRecording& recording, const CalibrationFit& fit) {
  CalibrationFit out = fit;
  const auto n = static_cast<std::size_t>(fit.taxels());
  if (static_cast<std::size_t>(recording.taxels()) != n) {
    throw std::invalid_argument("tare offsets: the recording has " +
                                std::to_string(recording.taxels()) + " taxels, the fit " +
                                std::to_string(n));
  }
  std::vector<double> sum(n, 0.0);
  std::vector<long> count(n, 0);
  for (const CalibrationSample& s : recording.samples) {
    const bool zero =
        std::all_of(s.pressure_pa.begin(), s.pressure_pa.end(), [](double p) { return p == 0; });
    if (!zero) break;  // the first load: the tare is over
    for (std::size_t k = 0; k < n; ++k) {
      const double raw = s.raw_counts[k];
      if (raw <= 0 || raw >= 4095) continue;  // at an ADC rail: clipped
      const double counts = recording.inverted ? 4095 - raw : raw;
      sum[k] += counts - fit.drift_counts_per_s[k] * s.t_s;
      ++count[k];
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (count[k] > 0 && fit.gain_counts_per_pa[k] > 0) {
      out.offset_counts[k] = sum[k] / static_cast<double>(count[k]);
    }
  }
  return out;
}

PiecewiseLinear FitResponseTable(const CalibrationRecording& recording, const CalibrationFit& fit,
                                 double extend_ratio) {
  const int n = fit.taxels();
  if (recording.taxels() != n) {
    throw std::invalid_argument("response table: the recording has " +
                                std::to_string(recording.taxels()) + " taxels, the fit " +
                                std::to_string(n));
  }
  std::vector<char> dead(static_cast<std::size_t>(n), 0);
  for (const int d : fit.dead) dead[static_cast<std::size_t>(d)] = 1;
  struct Sum {
    double x = 0, q = 0;
    long count = 0;
  };
  std::map<double, Sum> levels;
  for (const CalibrationSample& s : recording.samples) {
    if (!IsUniform(s) || !(s.pressure_pa.front() > 0)) continue;
    Sum& sum = levels[s.pressure_pa.front()];
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (dead[k] || !(fit.gain_counts_per_pa[k] > 0)) continue;
      const double raw = s.raw_counts[k];
      if (raw <= 0 || raw >= 4095) continue;  // at an ADC rail: clipped
      const double counts = recording.inverted ? 4095 - raw : raw;
      sum.x += (counts - fit.offset_counts[k] - fit.drift_counts_per_s[k] * s.t_s) /
               fit.gain_counts_per_pa[k];
      sum.q += s.pressure_pa.front() * UniformCouplingGain(fit, i);
      ++sum.count;
    }
  }
  std::vector<float> xs{0.0f}, ys{0.0f};
  for (const auto& [p, sum] : levels) {
    if (sum.count == 0) continue;
    const auto x = static_cast<float>(sum.x / static_cast<double>(sum.count));
    const auto q = static_cast<float>(sum.q / static_cast<double>(sum.count));
    if (!(x > xs.back()) || !(q > ys.back())) {
      throw std::invalid_argument("response table: the mean reading at " + std::to_string(p) +
                                  " Pa does not exceed the one below it");
    }
    xs.push_back(x);
    ys.push_back(q);
  }
  if (xs.size() < 3) {
    throw std::invalid_argument(
        "response table: needs at least 2 distinct uniform pressures above 0");
  }
  // Extended along the end segments: below 0 (a deconvolved or noisy reading), and past
  // the largest load up to extend_ratio × its reading.
  const std::size_t m = xs.size();
  const double low_slope = ys[1] / xs[1];
  const double high_slope = (ys[m - 1] - ys[m - 2]) / (xs[m - 1] - xs[m - 2]);
  const double x_low = -0.05 * xs.back();
  const double x_high = extend_ratio * xs.back();
  xs.insert(xs.begin(), static_cast<float>(x_low));
  ys.insert(ys.begin(), static_cast<float>(low_slope * x_low));
  if (x_high > xs.back()) {
    ys.push_back(static_cast<float>(ys.back() + high_slope * (x_high - xs.back())));
    xs.push_back(static_cast<float>(x_high));
  }
  return PiecewiseLinear(std::move(xs), std::move(ys));
}

CalibrationData ToCalibrationDataWithTable(const CalibrationFit& fit, const PiecewiseLinear& table,
                                           const CalibrationFitOptions& options) {
  CalibrationData data = ToCalibrationData(fit, options);
  data.pwl.clear();
  data.pwl.emplace_back(table);
  return data;
}

}  // namespace vtp
