// What a fit gives the calibration file and the runtime: ToCalibrationData (gains, offsets,
// dead taxels, the crosstalk as ratio, triplets or kernel, the response as the shared R⁻¹
// curve), the inverse curves, and the kernel's geometry (KernelOffsets, UniformCouplingGain).
// The fit itself is calibration_fit.cpp.
#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "stages/tactile/calibration_fit.h"
#include "stages/tactile/median.h"

namespace vtp {

CalibrationData ToCalibrationData(const CalibrationFit& fit, const CalibrationFitOptions& options) {
  CalibrationData data;
  data.sensor_id = fit.sensor_id;
  data.rows = fit.rows;
  data.cols = fit.cols;
  const int n = fit.taxels();
  const auto nz = static_cast<std::size_t>(n);
  std::vector<double> live_gain, live_offset;
  for (std::size_t i = 0; i < nz; ++i) {
    if (fit.gain_counts_per_pa[i] > 0) {
      live_gain.push_back(fit.gain_counts_per_pa[i]);
      live_offset.push_back(fit.offset_counts[i]);
    }
  }
  const double median_gain = Median(live_gain), median_offset = Median(live_offset);
  const double sign = fit.inverted ? -1 : 1;
  data.gain_pa_per_count.resize(nz);
  data.offset_counts.resize(nz);
  for (std::size_t i = 0; i < nz; ++i) {
    const bool live = fit.gain_counts_per_pa[i] > 0;
    const double g = live ? fit.gain_counts_per_pa[i] : median_gain;
    const double o = live ? fit.offset_counts[i] : median_offset;
    data.gain_pa_per_count[i] = sign / g;
    data.offset_counts[i] = fit.inverted ? options.adc_max_counts - o : o;
  }
  data.dead = fit.dead;
  if (!fit.coupling_kernel.empty()) {
    if (fit.wraps_columns && fit.cols > 2) {
      // On a cylinder the kernel's columns wrap: every entry C_ij listed (offsets that land
      // on one taxel of a narrow cylinder summed).
      data.crosstalk_symmetric = false;
      data.crosstalk_triplets = KernelEntries(fit.rows, fit.cols, true, fit.coupling_kernel);
    } else {
      data.crosstalk_kernel = fit.coupling_kernel;
    }
  } else if (fit.scan_ghost_ratio != 0) {
    // Non-symmetric: every entry C_ij listed, the ghost added to the left neighbour's.
    data.crosstalk_symmetric = false;
    const bool wraps = fit.wraps_columns && fit.cols > 2;
    for (int r = 0; r < fit.rows; ++r) {
      for (int c = 0; c < fit.cols; ++c) {
        const int i = r * fit.cols + c;
        const double left = fit.coupling_ratio + fit.scan_ghost_ratio;
        if (c > 0) data.crosstalk_triplets.push_back({i, i - 1, left});
        if (fit.coupling_ratio == 0) continue;
        if (c == 0 && wraps)
          data.crosstalk_triplets.push_back({i, i + fit.cols - 1, fit.coupling_ratio});
        if (c + 1 < fit.cols) data.crosstalk_triplets.push_back({i, i + 1, fit.coupling_ratio});
        if (c + 1 == fit.cols && wraps)
          data.crosstalk_triplets.push_back({i, i - c, fit.coupling_ratio});
        if (r > 0) data.crosstalk_triplets.push_back({i, i - fit.cols, fit.coupling_ratio});
        if (r + 1 < fit.rows)
          data.crosstalk_triplets.push_back({i, i + fit.cols, fit.coupling_ratio});
      }
    }
  } else if (fit.coupling_ratio != 0) {
    if (fit.wraps_columns && fit.cols > 2) {
      for (int r = 0; r < fit.rows; ++r) {
        for (int c = 0; c < fit.cols; ++c) {
          const int i = r * fit.cols + c;
          const int right = r * fit.cols + (c + 1) % fit.cols;  // wraps at the last column
          data.crosstalk_triplets.push_back(
              {std::min(i, right), std::max(i, right), fit.coupling_ratio});
          if (r + 1 < fit.rows)
            data.crosstalk_triplets.push_back({i, i + fit.cols, fit.coupling_ratio});
        }
      }
    } else {
      data.crosstalk_ratio = fit.coupling_ratio;
    }
  }
  const double q_max = options.pwl_range * std::max(fit.max_coupled_pressure_pa, 1.0);
  const double q_min = -0.05 * std::max(fit.max_coupled_pressure_pa, 1.0);
  if (!fit.response_curve.empty()) {
    const MonotoneResponseCurve& curve = fit.response_curve;
    data.pwl.emplace_back(
        InverseCurve([&](double q) { return curve.Value(q); }, q_min, q_max, options.pwl_points));
  } else if (fit.saturation_pressure_pa > 0) {
    data.pwl.emplace_back(
        SaturationInverseCurve(fit.saturation_pressure_pa, q_min, q_max, options.pwl_points));
  }
  return data;
}

std::vector<CouplingKernelTap> KernelOffsets(double radius_pitches) {
  std::vector<CouplingKernelTap> taps;
  if (!(radius_pitches > 0)) return taps;
  const int reach = static_cast<int>(std::floor(radius_pitches + 1e-9));
  const double r2 = radius_pitches * radius_pitches + 1e-9;
  for (int dr = -reach; dr <= reach; ++dr) {
    for (int dc = -reach; dc <= reach; ++dc) {
      if ((dr != 0 || dc != 0) && dr * dr + dc * dc <= r2) taps.push_back({dr, dc, 0});
    }
  }
  return taps;
}

double UniformCouplingGain(const CalibrationFit& fit, int i) {
  const int r = i / fit.cols, c = i % fit.cols;
  const bool wraps = fit.wraps_columns && fit.cols > 2;
  if (fit.coupling_kernel.empty()) {
    const int neighbours =
        (r > 0) + (r + 1 < fit.rows) + (c > 0 || wraps) + (c + 1 < fit.cols || wraps);
    return 1 + fit.coupling_ratio * neighbours;
  }
  double gain = 1;
  for (const CouplingKernelTap& tap : fit.coupling_kernel) {
    const int rr = r + tap.drow, cc = c + tap.dcol;
    if (rr < 0 || rr >= fit.rows || ((cc < 0 || cc >= fit.cols) && !wraps)) continue;
    gain += tap.value;
  }
  return gain;
}

double FittedResponse(const CalibrationFit& fit, double pressure_pa) {
  if (!fit.response_curve.empty()) return fit.response_curve.Value(pressure_pa);
  return SaturationResponse(pressure_pa, fit.saturation_pressure_pa);
}

PiecewiseLinear SaturationInverseCurve(double saturation_pressure_pa, double q_min_pa,
                                       double q_max_pa, int points) {
  return InverseCurve([&](double q) { return SaturationResponse(q, saturation_pressure_pa); },
                      q_min_pa, q_max_pa, points);
}

PiecewiseLinear InverseCurve(const std::function<double(double)>& response, double q_min_pa,
                             double q_max_pa, int points) {
  points = std::max(points, 2);
  std::vector<float> xs, ys;
  for (int k = 0; k < points; ++k) {
    const double q = q_min_pa + (q_max_pa - q_min_pa) * k / (points - 1);
    const auto x = static_cast<float>(response(q));
    if (!xs.empty() && !(x > xs.back())) continue;  // float resolution near saturation
    xs.push_back(x);
    ys.push_back(static_cast<float>(q));
  }
  return PiecewiseLinear(std::move(xs), std::move(ys));
}

}  // namespace vtp
