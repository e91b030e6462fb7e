#include "stages/sim/tactile_nonidealities.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "pipeline/check.h"

namespace vtp {

double TactileSimCalibration::Response(double pressure_pa) const {
  if (saturation_pressure_pa <= 0) return pressure_pa;
  if (mismatch.shape != SaturationShape::kExponential) {
    return mismatch.Response(pressure_pa, saturation_pressure_pa);
  }
  return saturation_pressure_pa * -std::expm1(-pressure_pa / saturation_pressure_pa);
}

double TactileSimCalibration::Counts(int taxel, double coupled_pressure_pa, double t_s) const {
  const auto i = static_cast<std::size_t>(taxel);
  const double response = coupled_pressure_pa != 0 ? Response(coupled_pressure_pa) : 0;
  if (mismatch.on) {
    const double temperature = mismatch.Temperature(t_s);
    return offset_counts[i] + drift_counts_per_s[i] * t_s +
           mismatch.settle_counts[i] * -std::expm1(-t_s / mismatch.settle_tau_s) +
           mismatch.thermal_offset_counts * temperature +
           gain[i] * (1 + mismatch.thermal_gain * temperature) * counts_per_n * pitch_m * pitch_m *
               response;
  }
  return offset_counts[i] + drift_counts_per_s[i] * t_s +
         gain[i] * counts_per_n * pitch_m * pitch_m * response;
}

namespace {

float ToRaw(double counts, bool inverted) {
  const double clipped = std::clamp(std::round(counts), 0.0, kAdcMaxCounts);
  return static_cast<float>(inverted ? kAdcMaxCounts - clipped : clipped);
}

}  // namespace

float TactileSimCalibration::NoiselessRaw(int taxel, double coupled_pressure_pa, double t_s) const {
  const auto i = static_cast<std::size_t>(taxel);
  if (fault[i] != TaxelFault::kNone) return fault_counts[i];
  return ToRaw(Counts(taxel, coupled_pressure_pa, t_s), inverted);
}

double TactileSimCalibration::FarNeighbours(std::span<const double> pressure_pa, int r,
                                            int c) const {
  double sum = 0;
  for (int dr = -3; dr <= 3; ++dr) {
    for (int dc = -3; dc <= 3; ++dc) {
      const int d2 = dr * dr + dc * dc;
      if (d2 < 2 || d2 > 9) continue;  // distance in [√2, 3] pitches
      const int rr = r + dr;
      int cc = c + dc;
      if (rr < 0 || rr >= rows) continue;
      if (cc < 0 || cc >= cols) {
        if (!(wraps_columns && cols > 6)) continue;
        cc = (cc + cols) % cols;
      }
      const double d = std::sqrt(static_cast<double>(d2));
      const double w = 2 * std::sqrt(2.0) / (d * d * d);  // (√2/d)³
      sum += w * pressure_pa[static_cast<std::size_t>(rr * cols + cc)];
    }
  }
  return sum;
}

void TactileSimCalibration::Couple(std::span<const double> pressure_pa,
                                   std::span<double> coupled_pa) const {
  VTP_CHECK(pressure_pa.size() >= static_cast<std::size_t>(size()));
  VTP_CHECK(coupled_pa.size() >= static_cast<std::size_t>(size()));
  const auto at = [&](int r, int c) { return pressure_pa[static_cast<std::size_t>(r * cols + c)]; };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      double neighbours = 0;
      if (r > 0) neighbours += at(r - 1, c);
      if (r + 1 < rows) neighbours += at(r + 1, c);
      if (c > 0) {
        neighbours += at(r, c - 1);
      } else if (wraps_columns && cols > 2) {
        neighbours += at(r, cols - 1);
      }
      if (c + 1 < cols) {
        neighbours += at(r, c + 1);
      } else if (wraps_columns && cols > 2) {
        neighbours += at(r, 0);
      }
      const double ghost = c > 0 ? scan_ghost_ratio * at(r, c - 1) : 0.0;
      double& out = coupled_pa[static_cast<std::size_t>(r * cols + c)];
      out = at(r, c) + coupling_ratio * neighbours + ghost;
      if (!mismatch.on) continue;
      // The ghost's longer reach, one-sided along the row (it does not wrap).
      double reach = mismatch.ghost_decay;
      for (int k = 2; k <= 4 && reach > 0 && c - k >= 0; ++k, reach *= mismatch.ghost_decay) {
        out += scan_ghost_ratio * reach * at(r, c - k);
      }
      if (mismatch.far_ratio > 0) out += mismatch.far_ratio * FarNeighbours(pressure_pa, r, c);
    }
  }
}

TactileSimCalibration DrawCalibration(const TactileSimParams& p, bool wraps_columns) {
  TactileSimCalibration cal;
  cal.rows = p.rows;
  cal.cols = p.cols;
  cal.pitch_m = p.pitch_m;
  cal.wraps_columns = wraps_columns;
  cal.counts_per_n = p.counts_per_n;
  cal.saturation_pressure_pa = p.saturation_pressure_pa;
  cal.coupling_ratio = p.coupling_ratio;
  cal.scan_ghost_ratio = p.scan_ghost_ratio;
  cal.noise_counts = p.noise_counts;
  cal.inverted = p.inverted;
  const int n = cal.size();
  VTP_CHECK(n >= 1 && n <= kMaxTaxels);

  // One stream, always drawn in the same order and amount.
  Random random(static_cast<std::uint64_t>(p.seed));
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    // A gain cannot reach zero or below: the rare draw past −0.95 is held there.
    cal.gain[k] = std::max(0.05, 1 + p.gain_spread * random.Gaussian());
    cal.offset_counts[k] = p.baseline_counts + p.offset_spread_counts * random.Gaussian();
    cal.drift_counts_per_s[k] = (random.Uniform() < 0.5 ? -1 : 1) * p.drift_counts_per_s;
  }
  // Faulty taxels: the first dead_taxels + stuck_taxels of a seeded permutation.
  std::array<std::int32_t, kMaxTaxels> order{};
  std::iota(order.begin(), order.begin() + n, 0);
  for (int i = n - 1; i > 0; --i) {
    const auto j = static_cast<std::size_t>(random.NextU64() % static_cast<std::uint64_t>(i + 1));
    std::swap(order[static_cast<std::size_t>(i)], order[j]);
  }
  for (int k = 0; k < p.dead_taxels + p.stuck_taxels; ++k) {
    const std::int32_t taxel = order[static_cast<std::size_t>(k)];
    const auto i = static_cast<std::size_t>(taxel);
    if (k < p.dead_taxels) {
      cal.fault[i] = TaxelFault::kDead;
      cal.fault_counts[i] = p.dead_reads_offset ? ToRaw(cal.offset_counts[i], p.inverted) : 0.0f;
      cal.dead_taxels[static_cast<std::size_t>(cal.dead_count++)] = taxel;
    } else {
      cal.fault[i] = TaxelFault::kStuck;
      cal.fault_counts[i] = static_cast<float>(std::round(p.stuck_counts));
      cal.stuck_taxels[static_cast<std::size_t>(cal.stuck_count++)] = taxel;
    }
  }
  std::sort(cal.dead_taxels.begin(), cal.dead_taxels.begin() + cal.dead_count);
  std::sort(cal.stuck_taxels.begin(), cal.stuck_taxels.begin() + cal.stuck_count);
  cal.mismatch = DrawMismatch(p.mismatch, p.seed, n);
  return cal;
}

namespace {

void RenderRaw(const TactileSimCalibration& cal, std::span<const double> pressure_pa, double t_s,
               Random& noise, const TactileMismatchState* state, std::span<double> coupled_pa,
               std::span<float> raw) {
  const int n = cal.size();
  VTP_CHECK(raw.size() >= static_cast<std::size_t>(n));
  std::span<const double> field = pressure_pa;
  if (cal.has_coupling()) {
    cal.Couple(pressure_pa, coupled_pa);
    field = coupled_pa;
  }
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    // Drawn for every taxel, faulty or not, so faults do not shift the noise stream.
    const double noise_counts = cal.noise_counts > 0 ? cal.noise_counts * noise.Gaussian() : 0;
    if (cal.fault[k] != TaxelFault::kNone) {
      raw[k] = cal.fault_counts[k];
      continue;
    }
    const double walk = state != nullptr ? state->walk_counts[k] : 0.0;
    raw[k] = ToRaw(cal.Counts(i, field[k], t_s) + walk + noise_counts, cal.inverted);
  }
}

}  // namespace

void RenderRawCounts(const TactileSimCalibration& cal, std::span<const double> pressure_pa,
                     double t_s, Random& noise, std::span<double> coupled_pa,
                     std::span<float> raw) {
  RenderRaw(cal, pressure_pa, t_s, noise, nullptr, coupled_pa, raw);
}

void RenderRawCountsWithState(const TactileSimCalibration& cal, std::span<double> pressure_pa,
                              double t_s, Random& noise, TactileMismatchState& state,
                              std::span<double> coupled_pa, std::span<float> raw) {
  if (cal.mismatch.on) {
    ApplyMismatchToPressure(cal.mismatch, cal.rows, cal.cols, t_s, state, pressure_pa, coupled_pa);
  }
  RenderRaw(cal, pressure_pa, t_s, noise, &state, coupled_pa, raw);
}

}  // namespace vtp
