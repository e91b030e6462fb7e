#include "stages/tactile/calibration_fit.h"

#include <SuiteSparseQR.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include "stages/tactile/median.h"

namespace vtp {

namespace {

/// R, dR/dq and dR/dκ at (q, κ), by the series near κ·q = 0.
struct Response {
  double value = 0;
  double d_pressure = 0;
  double d_kappa = 0;
};

Response EvaluateResponse(double q, double kappa) {
  const double x = kappa * q;
  Response r;
  if (std::abs(x) < 1e-4) {
    r.value = q * (1 - x / 2 + x * x / 6);
    r.d_pressure = 1 - x + x * x / 2;
    r.d_kappa = q * q * (-0.5 + x / 3);
  } else {
    r.value = -std::expm1(-x) / kappa;
    r.d_pressure = std::exp(-x);
    r.d_kappa = (q * r.d_pressure - r.value) / kappa;
  }
  return r;
}

std::string TaxelName(int i, int cols) {
  return "taxel " + std::to_string(i) + " (row " + std::to_string(i / cols) + ", col " +
         std::to_string(i % cols) + ")";
}

/// Sum of the 4-neighbours' values of every taxel (columns wrapping when asked).
void NeighbourSums(const std::vector<double>& p, int rows, int cols, bool wraps,
                   std::vector<double>& out) {
  out.assign(p.size(), 0.0);
  const bool wrap = wraps && cols > 2;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      double s = 0;
      if (r > 0) s += p[static_cast<std::size_t>((r - 1) * cols + c)];
      if (r + 1 < rows) s += p[static_cast<std::size_t>((r + 1) * cols + c)];
      if (c > 0) {
        s += p[static_cast<std::size_t>(r * cols + c - 1)];
      } else if (wrap) {
        s += p[static_cast<std::size_t>(r * cols + cols - 1)];
      }
      if (c + 1 < cols) {
        s += p[static_cast<std::size_t>(r * cols + c + 1)];
      } else if (wrap) {
        s += p[static_cast<std::size_t>(r * cols)];
      }
      out[static_cast<std::size_t>(r * cols + c)] = s;
    }
  }
}

/// One usable reading, scaled: counts, own, neighbours' and the previous taxel's (one
/// column back: the scan ghost's source, 0 in column 0) pressure / P, time / T.
struct Reading {
  int taxel = 0;
  double counts = 0;
  double pressure = 0;
  double neighbours = 0;
  double previous = 0;
  double time = 0;
  const double* kernel = nullptr;  ///< the kernel offsets' pressures / P (kernel fit only)
};

/// The scaled unknowns: per active taxel (offset, drift·T, gain·P), then ratio, κ·P and
/// the scan ghost.
struct Params {
  std::vector<double> offset, drift, gain;
  double ratio = 0;
  double kappa = 0;
  double ghost = 0;
  std::vector<double> kernel;  ///< one per kernel offset
  /// The monotone response (empty: the exponential, κ): ln of its slopes, θ_0 = 0 fixed,
  /// and the curve they give (pressures / P).
  std::vector<double> theta;
  MonotoneResponseCurve curve;

  /// q: the coupled pressure of a reading.
  double Coupled(const Reading& r) const {
    double q = r.pressure + ratio * r.neighbours + ghost * r.previous;
    for (std::size_t k = 0; k < kernel.size(); ++k) q += kernel[k] * r.kernel[k];
    return q;
  }
};

/// The global unknowns, in their fixed order after the 3 per taxel.
enum Global { kRatio, kKappa, kGhost, kGlobals };

/// R and its derivatives at q under `p`'s response (the monotone curve's θ: SlopeDerivatives).
Response Respond(const Params& p, double q) {
  if (p.curve.empty()) return EvaluateResponse(q, p.kappa);
  Response r;
  r.value = p.curve.Value(q);
  r.d_pressure = p.curve.Slope(q);
  return r;
}

MonotoneResponseCurve CurveOf(double spacing, const std::vector<double>& theta) {
  std::vector<double> slopes(theta.size());
  for (std::size_t k = 0; k < theta.size(); ++k) slopes[k] = std::exp(theta[k]);
  return MonotoneResponseCurve(spacing, std::move(slopes));
}

/// Owns a cholmod_common for the SPQR solves.
class SparseLeastSquares {
 public:
  SparseLeastSquares() {
    cholmod_l_start(&common_);
    common_.print = 0;
  }
  ~SparseLeastSquares() { cholmod_l_finish(&common_); }
  SparseLeastSquares(const SparseLeastSquares&) = delete;
  SparseLeastSquares& operator=(const SparseLeastSquares&) = delete;

  /// min ‖A·x − b‖ for A (rows × cols) given as triplets.
  std::vector<double> Solve(long rows, long cols, const std::vector<long>& ti,
                            const std::vector<long>& tj, const std::vector<double>& tx,
                            const std::vector<double>& b) {
    cholmod_triplet* t =
        cholmod_l_allocate_triplet(static_cast<std::size_t>(rows), static_cast<std::size_t>(cols),
                                   tx.size(), 0, CHOLMOD_REAL, &common_);
    if (t == nullptr) throw std::runtime_error("calibration fit: out of memory");
    auto* ii = static_cast<SuiteSparse_long*>(t->i);
    auto* jj = static_cast<SuiteSparse_long*>(t->j);
    auto* xx = static_cast<double*>(t->x);
    for (std::size_t k = 0; k < tx.size(); ++k) {
      ii[k] = ti[k];
      jj[k] = tj[k];
      xx[k] = tx[k];
    }
    t->nnz = tx.size();
    cholmod_sparse* a = cholmod_l_triplet_to_sparse(t, tx.size(), &common_);
    cholmod_l_free_triplet(&t, &common_);
    cholmod_dense* rhs = cholmod_l_allocate_dense(
        static_cast<std::size_t>(rows), 1, static_cast<std::size_t>(rows), CHOLMOD_REAL, &common_);
    std::copy(b.begin(), b.end(), static_cast<double*>(rhs->x));
    cholmod_dense* x =
        SuiteSparseQR<double>(SPQR_ORDERING_DEFAULT, SPQR_DEFAULT_TOL, a, rhs, &common_);
    std::vector<double> out;
    if (x != nullptr) {
      const auto* xv = static_cast<const double*>(x->x);
      out.assign(xv, xv + cols);
    }
    cholmod_l_free_dense(&x, &common_);
    cholmod_l_free_dense(&rhs, &common_);
    cholmod_l_free_sparse(&a, &common_);
    if (out.empty()) throw std::runtime_error("calibration fit: SPQR failed");
    return out;
  }

 private:
  cholmod_common common_{};
};

class Fitter {
 public:
  Fitter(std::vector<Reading> readings, std::vector<int> active, int taxels, bool fit_drift,
         bool fit_ratio, bool fit_kappa, bool fit_ghost, int kernel_taps)
      : readings_(std::move(readings)),
        active_(std::move(active)),
        slot_(static_cast<std::size_t>(taxels), -1),
        fit_drift_(fit_drift),
        fitted_{fit_ratio, fit_kappa, fit_ghost} {
    for (std::size_t a = 0; a < active_.size(); ++a) {
      slot_[static_cast<std::size_t>(active_[a])] = static_cast<int>(a);
    }
    const std::size_t n = active_.size();
    params_.offset.assign(n, 0);
    params_.drift.assign(n, 0);
    params_.gain.assign(n, 0);
    params_.kernel.assign(static_cast<std::size_t>(kernel_taps), 0);
  }

  /// Runs Gauss–Newton; returns the iterations taken.
  int Run(int max_iterations, bool& converged) {
    converged = false;
    Step(/*linear_only=*/true);
    double cost = Cost(params_);
    if (!fitted_[kRatio] && !fitted_[kKappa] && !fitted_[kGhost] && params_.kernel.empty() &&
        params_.theta.empty()) {
      converged = true;
      return 1;
    }
    int it = 1;
    for (; it < max_iterations; ++it) {
      const Params before = params_;
      const std::vector<double> delta = Delta(/*linear_only=*/false);
      double step = 1;
      double new_cost = cost;
      for (int halvings = 0; halvings < 20; ++halvings, step /= 2) {
        params_ = Apply(before, delta, step);
        new_cost = Cost(params_);
        if (new_cost <= cost) break;
      }
      if (new_cost > cost) {
        params_ = before;
        converged = true;  // no descent left: at the minimum to rounding
        break;
      }
      const double decrease = cost - new_cost;
      cost = new_cost;
      if (decrease <= 1e-12 * std::max(cost, 1e-300)) {
        converged = true;
        ++it;
        break;
      }
    }
    return it;
  }

  /// From here on R is the monotone curve of `segments` segments `spacing` apart (scaled),
  /// started from the exponential's slopes exp(−κ·q_k); κ is no longer fitted.
  void UseMonotone(double spacing, int segments) {
    params_.theta.assign(static_cast<std::size_t>(segments) + 1, 0.0);
    for (int k = 1; k <= segments; ++k) {
      params_.theta[static_cast<std::size_t>(k)] = -params_.kappa * spacing * k;
    }
    params_.curve = CurveOf(spacing, params_.theta);
    params_.kappa = 0;
    fitted_[kKappa] = false;
  }

  const Params& params() const { return params_; }
  const std::vector<Reading>& readings() const { return readings_; }
  int Slot(int taxel) const { return slot_[static_cast<std::size_t>(taxel)]; }

  double Predict(const Params& p, const Reading& r) const {
    const auto a = static_cast<std::size_t>(Slot(r.taxel));
    const Response resp = Respond(p, p.Coupled(r));
    return p.offset[a] + p.drift[a] * r.time + p.gain[a] * resp.value;
  }

 private:
  int Columns(bool linear_only) const {
    int n = static_cast<int>(active_.size()) * 3;
    if (!linear_only) {
      for (const bool f : fitted_) n += f ? 1 : 0;
      n += static_cast<int>(params_.kernel.size());
      n += Shapes();
    }
    return n;
  }

  /// The monotone curve's fitted slopes θ_1..θ_K (0 with the exponential).
  int Shapes() const {
    return params_.theta.empty() ? 0 : static_cast<int>(params_.theta.size()) - 1;
  }

  void Step(bool linear_only) { params_ = Apply(params_, Delta(linear_only), 1); }

  std::vector<double> Delta(bool linear_only) {
    const long m = static_cast<long>(readings_.size());
    const int n_cols = Columns(linear_only);
    const long first_global = static_cast<long>(active_.size()) * 3;
    // The fitted globals take the columns after the taxels', in their order.
    std::array<long, kGlobals> column{};
    long next = first_global;
    for (int g = 0; g < kGlobals; ++g)
      column[static_cast<std::size_t>(g)] = fitted_[static_cast<std::size_t>(g)] ? next++ : -1;
    const long first_kernel = next;  // the kernel's taps after the fitted globals
    const std::size_t taps = params_.kernel.size();
    const long first_shape = first_kernel + static_cast<long>(taps);  // then θ_1..θ_K
    const auto shapes = static_cast<std::size_t>(Shapes());
    std::vector<double> d_slopes;
    std::vector<long> ti, tj;
    std::vector<double> tx, b(static_cast<std::size_t>(m));
    ti.reserve(static_cast<std::size_t>(m) * 5);
    tj.reserve(ti.capacity());
    tx.reserve(ti.capacity());
    auto add = [&](long row, long col, double v) {
      ti.push_back(row);
      tj.push_back(col);
      tx.push_back(v);
    };
    for (long k = 0; k < m; ++k) {
      const Reading& r = readings_[static_cast<std::size_t>(k)];
      const auto a = static_cast<std::size_t>(Slot(r.taxel));
      const long base = static_cast<long>(a) * 3;
      const double q = params_.Coupled(r);
      const Response resp = Respond(params_, q);
      b[static_cast<std::size_t>(k)] = r.counts - Predict(params_, r);
      add(k, base, 1.0);
      // Without drift the column is kept (zero) so the layout does not change.
      if (fit_drift_) add(k, base + 1, r.time);
      add(k, base + 2, resp.value);
      if (!linear_only) {
        const double slope = params_.gain[a] * resp.d_pressure;
        if (column[kRatio] >= 0) add(k, column[kRatio], slope * r.neighbours);
        if (column[kKappa] >= 0) add(k, column[kKappa], params_.gain[a] * resp.d_kappa);
        if (column[kGhost] >= 0 && r.previous != 0) add(k, column[kGhost], slope * r.previous);
        for (std::size_t t = 0; t < taps; ++t) {
          if (r.kernel[t] != 0) add(k, first_kernel + static_cast<long>(t), slope * r.kernel[t]);
        }
        if (shapes > 0) {
          // dR/dθ_m = s_m · dR/ds_m.
          params_.curve.SlopeDerivatives(q, d_slopes);
          const std::vector<double>& s = params_.curve.slopes();
          for (std::size_t m = 1; m <= shapes; ++m) {
            if (d_slopes[m] != 0) {
              add(k, first_shape + static_cast<long>(m) - 1, params_.gain[a] * s[m] * d_slopes[m]);
            }
          }
        }
      }
    }
    const std::vector<double> solved = solver_.Solve(m, n_cols, ti, tj, tx, b);
    // Back to the fixed layout: the taxels' 3 each, then every global (0 when not fitted).
    std::vector<double> delta(static_cast<std::size_t>(first_global) + kGlobals + taps + shapes,
                              0.0);
    std::copy_n(solved.begin(), first_global, delta.begin());
    if (!linear_only) {
      for (int g = 0; g < kGlobals; ++g) {
        const long c = column[static_cast<std::size_t>(g)];
        if (c >= 0) {
          delta[static_cast<std::size_t>(first_global + g)] = solved[static_cast<std::size_t>(c)];
        }
      }
      for (std::size_t t = 0; t < taps; ++t) {
        delta[static_cast<std::size_t>(first_global) + kGlobals + t] =
            solved[static_cast<std::size_t>(first_kernel) + t];
      }
      for (std::size_t m = 0; m < shapes; ++m) {
        delta[static_cast<std::size_t>(first_global) + kGlobals + taps + m] =
            solved[static_cast<std::size_t>(first_shape) + m];
      }
    }
    return delta;
  }

  Params Apply(const Params& p, const std::vector<double>& delta, double step) const {
    Params out = p;
    for (std::size_t a = 0; a < active_.size(); ++a) {
      out.offset[a] += step * delta[3 * a];
      out.drift[a] += step * delta[3 * a + 1];
      out.gain[a] += step * delta[3 * a + 2];
    }
    out.ratio += step * delta[3 * active_.size() + kRatio];
    out.kappa += step * delta[3 * active_.size() + kKappa];
    out.ghost += step * delta[3 * active_.size() + kGhost];
    for (std::size_t t = 0; t < out.kernel.size(); ++t) {
      out.kernel[t] += step * delta[3 * active_.size() + kGlobals + t];
    }
    if (!out.theta.empty()) {
      const std::size_t first = 3 * active_.size() + kGlobals + out.kernel.size();
      for (std::size_t m = 1; m < out.theta.size(); ++m) {
        out.theta[m] += step * delta[first + m - 1];
      }
      out.curve = CurveOf(out.curve.knot_spacing(), out.theta);
    }
    return out;
  }

  double Cost(const Params& p) const {
    double sum = 0;
    for (const Reading& r : readings_) {
      const double e = r.counts - Predict(p, r);
      sum += e * e;
    }
    return sum;
  }

  std::vector<Reading> readings_;
  std::vector<int> active_;
  std::vector<int> slot_;
  bool fit_drift_;
  std::array<bool, kGlobals> fitted_;
  Params params_;
  SparseLeastSquares solver_;
};

void CheckRecording(const CalibrationRecording& rec) {
  if (rec.rows <= 0 || rec.cols <= 0) {
    throw std::invalid_argument("calibration recording: rows and cols must be positive");
  }
  const auto n = static_cast<std::size_t>(rec.taxels());
  for (std::size_t f = 0; f < rec.samples.size(); ++f) {
    const CalibrationSample& s = rec.samples[f];
    if (s.pressure_pa.size() != n || s.raw_counts.size() != n) {
      throw std::invalid_argument("calibration recording: frame " + std::to_string(f) + " has " +
                                  std::to_string(s.raw_counts.size()) + " readings and " +
                                  std::to_string(s.pressure_pa.size()) + " pressures, not " +
                                  std::to_string(n));
    }
    if (!std::isfinite(s.t_s)) {
      throw std::invalid_argument("calibration recording: frame " + std::to_string(f) +
                                  ": time is not finite");
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.pressure_pa[i]) || !std::isfinite(s.raw_counts[i])) {
        throw std::invalid_argument("calibration recording: frame " + std::to_string(f) + ", " +
                                    TaxelName(static_cast<int>(i), rec.cols) +
                                    ": value is not finite");
      }
    }
  }
}

}  // namespace

double SaturationResponse(double pressure_pa, double saturation_pressure_pa) {
  if (saturation_pressure_pa <= 0) return pressure_pa;
  return EvaluateResponse(pressure_pa, 1 / saturation_pressure_pa).value;
}

CalibrationFit FitCalibration(const CalibrationRecording& rec,
                              const CalibrationFitOptions& options) {
  CheckRecording(rec);
  const int n = rec.taxels();
  const auto nz = static_cast<std::size_t>(n);
  {
    std::set<int> loads;
    for (const CalibrationSample& s : rec.samples) loads.insert(s.load_id);
    if (loads.size() < 3) {
      throw std::invalid_argument("calibration recording: " + std::to_string(loads.size()) +
                                  " distinct loads; at least 3 are needed");
    }
  }

  // Scales: largest |pressure| and |time|.
  double p_scale = 0, t_scale = 0;
  for (const CalibrationSample& s : rec.samples) {
    for (double p : s.pressure_pa) p_scale = std::max(p_scale, std::abs(p));
    t_scale = std::max(t_scale, std::abs(s.t_s));
  }
  if (!(p_scale > 0)) throw std::invalid_argument("calibration recording: no load is nonzero");
  double t_min = std::numeric_limits<double>::infinity(), t_max = -t_min;
  for (const CalibrationSample& s : rec.samples) {
    t_min = std::min(t_min, s.t_s);
    t_max = std::max(t_max, s.t_s);
  }
  const bool fit_drift = options.fit_drift && t_max - t_min > 0;
  if (!(t_scale > 0)) t_scale = 1;

  // Taxels whose reading never changes are dead.
  std::vector<char> dead(nz, 1);
  for (std::size_t i = 0; i < nz; ++i) {
    const float first = rec.samples.front().raw_counts[i];
    for (const CalibrationSample& s : rec.samples) {
      if (s.raw_counts[i] != first) {
        dead[i] = 0;
        break;
      }
    }
  }

  // The kernel's offsets, and per frame and taxel the pressures at them / P (0 off the
  // array; columns wrapping on a cylinder).
  const std::vector<CouplingKernelTap> taps = KernelOffsets(options.coupling_kernel_radius_pitches);
  const std::size_t n_taps = taps.size();
  std::vector<double> kernel_values(n_taps * nz * rec.samples.size(), 0.0);
  // Every usable reading, scaled.
  std::vector<Reading> all;
  all.reserve(rec.samples.size() * nz);
  double max_q = 0;
  std::vector<double> sums;
  const auto cols = static_cast<std::size_t>(rec.cols);
  const bool wrap_kernel = rec.wraps_columns && rec.cols > 2;
  for (std::size_t f = 0; f < rec.samples.size(); ++f) {
    const CalibrationSample& s = rec.samples[f];
    NeighbourSums(s.pressure_pa, rec.rows, rec.cols, rec.wraps_columns, sums);
    for (std::size_t i = 0; i < nz; ++i) {
      const double raw = s.raw_counts[i];
      if (raw <= 0 || raw >= options.adc_max_counts) continue;  // at a rail: clipped
      Reading r;
      r.taxel = static_cast<int>(i);
      r.counts = rec.inverted ? options.adc_max_counts - raw : raw;
      r.pressure = s.pressure_pa[i] / p_scale;
      r.neighbours = sums[i] / p_scale;
      r.previous = i % cols > 0 ? s.pressure_pa[i - 1] / p_scale : 0.0;
      r.time = s.t_s / t_scale;
      if (n_taps > 0) {
        double* values = kernel_values.data() + (f * nz + i) * n_taps;
        const int row = static_cast<int>(i / cols), col = static_cast<int>(i % cols);
        for (std::size_t t = 0; t < n_taps; ++t) {
          const int rr = row + taps[t].drow;
          int cc = col + taps[t].dcol;
          if (wrap_kernel) cc = ((cc % rec.cols) + rec.cols) % rec.cols;
          if (rr < 0 || rr >= rec.rows || cc < 0 || cc >= rec.cols) continue;
          values[t] = s.pressure_pa[static_cast<std::size_t>(rr * rec.cols + cc)] / p_scale;
        }
        r.kernel = values;
      }
      all.push_back(r);
    }
  }

  CalibrationFit fit;
  for (int pass = 0; pass < 4; ++pass) {
    // Active taxels: not dead, and with readings that determine their unknowns.
    std::vector<int> count(nz, 0);
    std::vector<double> p_min(nz, std::numeric_limits<double>::infinity());
    std::vector<double> p_max(nz, -std::numeric_limits<double>::infinity());
    std::vector<Reading> used;
    used.reserve(all.size());
    for (const Reading& r : all) {
      const auto i = static_cast<std::size_t>(r.taxel);
      if (dead[i]) continue;
      used.push_back(r);
      ++count[i];
      p_min[i] = std::min(p_min[i], r.pressure);
      p_max[i] = std::max(p_max[i], r.pressure);
    }
    std::vector<int> active;
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      if (dead[k]) continue;
      if (count[k] < 3 || !(p_max[k] - p_min[k] > 1e-9)) {
        throw std::invalid_argument("calibration recording: " + TaxelName(i, rec.cols) + " has " +
                                    std::to_string(count[k]) +
                                    " unclipped readings and no two distinct loads: its gain "
                                    "and offset are undetermined");
      }
      active.push_back(i);
    }
    if (active.empty()) throw std::invalid_argument("calibration recording: every taxel is dead");

    Fitter fitter(std::move(used), active, n, fit_drift, options.fit_coupling && n_taps == 0,
                  options.fit_saturation, options.fit_scan_ghost && n_taps == 0,
                  static_cast<int>(n_taps));
    fit.iterations = fitter.Run(options.max_iterations, fit.converged);
    if (options.response_shape == ResponseShape::kMonotone) {
      // The monotone curve's knots up to the largest coupled load the exponential fit sees.
      const int segments = std::max(options.response_segments, 1);
      double q_top = 0;
      for (const Reading& r : fitter.readings()) {
        q_top = std::max(q_top, fitter.params().Coupled(r));
      }
      fitter.UseMonotone(q_top / segments, segments);
      fit.iterations += fitter.Run(options.max_iterations, fit.converged);
    }
    const Params& p = fitter.params();

    // Taxels with a gain far below the median do not respond: dead; fit again without them.
    std::vector<double> gains(p.gain.begin(), p.gain.end());
    const double median_gain = Median(gains);
    bool new_dead = false;
    for (std::size_t a = 0; a < active.size(); ++a) {
      if (p.gain[a] < options.dead_gain_ratio * median_gain) {
        dead[static_cast<std::size_t>(active[a])] = 1;
        new_dead = true;
      }
    }
    if (new_dead && pass < 3) continue;

    fit.sensor_id = rec.sensor_id;
    fit.rows = rec.rows;
    fit.cols = rec.cols;
    fit.wraps_columns = rec.wraps_columns;
    fit.inverted = rec.inverted;
    fit.gain_counts_per_pa.assign(nz, 0);
    fit.offset_counts.assign(nz, 0);
    fit.drift_counts_per_s.assign(nz, 0);
    fit.rms_counts.assign(nz, 0);
    fit.readings.assign(nz, 0);
    fit.dead.clear();
    for (int i = 0; i < n; ++i) {
      const int a = fitter.Slot(i);
      if (a < 0 || dead[static_cast<std::size_t>(i)]) {
        fit.dead.push_back(i);
        continue;
      }
      const auto k = static_cast<std::size_t>(i), ak = static_cast<std::size_t>(a);
      fit.gain_counts_per_pa[k] = p.gain[ak] / p_scale;
      fit.offset_counts[k] = p.offset[ak];
      fit.drift_counts_per_s[k] = p.drift[ak] / t_scale;
    }
    fit.coupling_ratio = p.ratio;
    fit.scan_ghost_ratio = p.ghost;
    fit.coupling_kernel = taps;
    for (std::size_t t = 0; t < n_taps; ++t) fit.coupling_kernel[t].value = p.kernel[t];
    const double kappa = p.kappa / p_scale;
    fit.saturation_pressure_pa = kappa > 1e-12 / p_scale ? 1 / kappa : 0;
    fit.response_curve =
        p.curve.empty() ? MonotoneResponseCurve()
                        : MonotoneResponseCurve(p.curve.knot_spacing() * p_scale, p.curve.slopes());
    double sum_sq = 0, max_abs = 0;
    std::vector<double> taxel_sq(nz, 0);
    for (const Reading& r : fitter.readings()) {
      const double e = r.counts - fitter.Predict(p, r);
      const auto k = static_cast<std::size_t>(r.taxel);
      taxel_sq[k] += e * e;
      ++fit.readings[k];
      sum_sq += e * e;
      max_abs = std::max(max_abs, std::abs(e));
      max_q = std::max(max_q, p.Coupled(r) * p_scale);
    }
    for (std::size_t k = 0; k < nz; ++k) {
      if (fit.readings[k] > 0) fit.rms_counts[k] = std::sqrt(taxel_sq[k] / fit.readings[k]);
    }
    fit.rms_counts_all = fitter.readings().empty()
                             ? 0
                             : std::sqrt(sum_sq / static_cast<double>(fitter.readings().size()));
    fit.max_abs_residual_counts = max_abs;
    fit.max_coupled_pressure_pa = max_q;
    // A p_sat beyond 10⁴ × the largest load bends the response by under 0.005 %: linear.
    if (fit.saturation_pressure_pa > 1e4 * max_q) fit.saturation_pressure_pa = 0;
    break;
  }
  return fit;
}

}  // namespace vtp
