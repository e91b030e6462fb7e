#pragma once
/// @file
/// Fits a taxel array's calibration from a recording of known loads (`vtpipe calibrate`).
///
/// A recording is a list of frames, each with the raw counts of every taxel and the known
/// true pressure on every taxel: uniform-pressure steps over the whole array (how the
/// grasping paper calibrated its arrays) and indenter presses with a known pressure field.
///
/// Model, for taxel i, frame f at time t_f (p the known pressure, s_f,i = Σ of the
/// 4-neighbours' p, columns wrapping on a cylinder):
///   q_f,i = p_f,i + ratio · s_f,i (+ ghost · p_f,i−1)      crosstalk, C = I + ratio·adjacency
///           (the scan ghost, p_f,i−1 the taxel one column back, only with fit_scan_ghost)
///   R(q)  = (1 − exp(−κ·q)) / κ,  κ = 1 / p_sat           saturation (R = q when κ = 0)
///   c_f,i = offset_i + drift_i · t_f + gain_i · R(q_f,i)     counts (4095 − raw if inverted)
/// This is TactileSim's forward model (stages/sim/tactile_nonidealities.h) with
/// gain_i = gain · counts_per_n · pitch² in counts per Pa.
///
/// Method: Gauss–Newton on all unknowns at once — offset, drift, gain per taxel (3 per
/// taxel) plus the global ratio and κ (and ghost) — started from ratio = κ = 0. Each step solves
/// one sparse least-squares problem over every taxel and frame, J·δ = residual, with SPQR
/// (SuiteSparseQR): one row per (frame, taxel) reading, nonzeros in that taxel's three
/// columns and the two global columns. Pressures, times and gains are scaled to order 1
/// first. A step that does not lower the cost is halved (up to 20 times); the iteration
/// stops when the cost falls by less than 1e-12 relatively. With ratio and κ fixed the
/// problem is linear and the first step is its exact solution. Readings at the ADC rails
/// (0 or 4095) are left out; taxels that never change, or whose gain comes out below
/// `dead_gain_ratio` of the median, are dead and left out (their known pressure still
/// couples into their neighbours).
///
/// With CalibrationFitOptions::coupling_kernel_radius_pitches > 0 the crosstalk is a
/// kernel instead of the ratio (and ghost): q_f,i = p_f,i + Σ_k c_k · p_f,i+o_k over every
/// offset o_k = (drow, dcol) ≠ 0 with drow² + dcol² ≤ radius², one unknown c_k per
/// offset (global columns like the ratio's), so distance-dependent and one-sided coupling
/// (a scan ghost) are fitted with no assumption about their form. Uniform loads only
/// give Σ c_k (and the edges' partial sums); the presses of a small punch tell the
/// offsets apart.
///
/// With CalibrationFitOptions::response_shape = kMonotone, R is a flexible monotone curve
/// instead of the exponential (calibration_response_curve.h: piecewise quadratic, its
/// slope the linear interpolation of exp(θ_k) at K + 1 knots evenly spaced up to the
/// session's largest coupled load, θ_0 = 0), fitted jointly with the rest: the exponential
/// fit first (its κ gives the start θ_k = −κ·q_k), then Gauss–Newton on every unknown with
/// θ_1..θ_K in place of κ. A sensor whose saturation is not exponential (a tanh) then
/// leaves the crosstalk and offsets unbiased by the shape's misfit.

#include <cstdint>
#include <functional>
#include <vector>

#include "stages/tactile/calibration_file.h"
#include "stages/tactile/calibration_response_curve.h"
#include "stages/tactile/piecewise_linear.h"

namespace vtp {

/// One frame of a calibration recording.
struct CalibrationSample {
  int load_id = 0;                  ///< which known load (frames of one load share it)
  double t_s = 0;                   ///< time since the start of the recording
  std::vector<double> pressure_pa;  ///< known true pressure per taxel, row-major
  std::vector<float> raw_counts;    ///< the sensor's reading per taxel, row-major
};

/// A calibration session: frames of known loads on one sensor.
struct CalibrationRecording {
  std::uint32_t sensor_id = 0;
  int rows = 0;
  int cols = 0;
  bool wraps_columns = false;  ///< a cylinder: the first and last columns are neighbours
  bool inverted = false;       ///< counts fall with pressure: counts = 4095 − raw
  std::vector<CalibrationSample> samples;

  int taxels() const { return rows * cols; }
};

/// The response curve's form (the fit's R).
enum class ResponseShape {
  kExponential,  ///< R(q) = (1 − exp(−κ·q))/κ, one unknown κ (the default)
  kMonotone,     ///< a monotone curve of `response_segments` segments (see the file comment)
};

struct CalibrationFitOptions {
  bool fit_coupling = true;  ///< fit the crosstalk ratio (else 0)
  /// Fit a scan ghost too (else 0): q gains ghost · p of the taxel one column back. Off by
  /// default: uniform steps cannot tell it from the ratio (only presses can), and a fitted
  /// ghost makes the file's crosstalk non-symmetric triplets.
  bool fit_scan_ghost = false;
  bool fit_saturation = true;  ///< fit κ = 1/p_sat (else linear)
  bool fit_drift = true;       ///< fit a per-taxel drift (else 0)
  /// > 0: fit a coupling kernel (one coefficient per neighbour offset within this many
  /// pitches) instead of the ratio and ghost; 0: the 4-neighbour ratio (the default).
  double coupling_kernel_radius_pitches = 0;
  /// The response's form; kMonotone ignores fit_saturation.
  ResponseShape response_shape = ResponseShape::kExponential;
  int response_segments = 8;  ///< kMonotone: segments K (K + 1 knots, K fitted slopes), ≥ 1
  int max_iterations = 30;
  double adc_max_counts = 4095;  ///< readings at 0 or here are clipped: left out
  double dead_gain_ratio = 0.2;  ///< gain below this × the median gain: dead
  int pwl_points = 161;          ///< breakpoints of the inverse-saturation curve
  double pwl_range = 2.0;        ///< the curve covers this × the largest coupled load
};

/// The fitted calibration and how well it fits.
struct CalibrationFit {
  std::uint32_t sensor_id = 0;
  int rows = 0;
  int cols = 0;
  bool wraps_columns = false;
  bool inverted = false;
  std::vector<double> gain_counts_per_pa;  ///< slope at zero load, per taxel (0 if dead)
  std::vector<double> offset_counts;       ///< unloaded counts at t = 0 (not inverted)
  std::vector<double> drift_counts_per_s;
  double coupling_ratio = 0;
  /// One-sided coupling to the taxel one column back in the row (a scanned array's ghost,
  /// tactile_nonidealities.h). Fitted only with CalibrationFitOptions::fit_scan_ghost
  /// (`vtpipe calibrate` does not set it); TrueCalibrationFit copies the simulator's.
  double scan_ghost_ratio = 0;
  /// The fitted coupling kernel (with coupling_kernel_radius_pitches > 0; then the ratio
  /// and ghost are 0), offsets in row-major order.
  std::vector<CouplingKernelTap> coupling_kernel;
  /// p_sat = 1/κ; 0 = linear (also when κ ≤ 0, or p_sat > 10⁴ × the largest load, where
  /// the curve bends by under 0.005 %).
  double saturation_pressure_pa = 0;
  /// With ResponseShape::kMonotone: the fitted curve R (Pa to Pa, slope 1 at 0), knots up
  /// to the largest coupled load; then saturation_pressure_pa is 0. Empty otherwise.
  MonotoneResponseCurve response_curve;
  std::vector<int> dead;           ///< taxel indices, ascending
  std::vector<double> rms_counts;  ///< residual RMS per taxel (0 if dead)
  std::vector<int> readings;       ///< readings used per taxel
  double rms_counts_all = 0;       ///< over every reading used
  double max_abs_residual_counts = 0;
  double max_coupled_pressure_pa = 0;  ///< largest q in the recording
  int iterations = 0;
  bool converged = false;
  int taxels() const { return rows * cols; }
};

/// Fits the model above. Throws std::invalid_argument when the recording is inconsistent
/// (sizes, non-finite values) or too poor to fit (fewer than 3 distinct loads, or a
/// taxel's readings do not determine its gain, offset and drift).
CalibrationFit FitCalibration(const CalibrationRecording& recording,
                              const CalibrationFitOptions& options = {});

/// R(q) for a saturation pressure p_sat (0 = linear).
double SaturationResponse(double pressure_pa, double saturation_pressure_pa);

/// The fit's R(q): its monotone curve if it has one, else SaturationResponse.
double FittedResponse(const CalibrationFit& fit, double pressure_pa);

/// The kernel offsets (drow, dcol) ≠ 0 with drow² + dcol² ≤ radius², row-major.
std::vector<CouplingKernelTap> KernelOffsets(double radius_pitches);

/// 1 + the coupling taxel i reads from its neighbours under a uniform load (the ratio
/// times its neighbour count, or its kernel taps that land on the array).
double UniformCouplingGain(const CalibrationFit& fit, int i);

/// R⁻¹ as a curve: `points` (≥ 2) breakpoints (R(q), q) for q uniform over [q_min, q_max]
/// (linear interpolation is then off by about ((q_max − q_min)/(points − 1))² / (8·p_sat)
/// everywhere), dropping any whose R(q) does not exceed the last in float. p_sat > 0 and
/// q_min < q_max (R must stay below p_sat: q_max finite).
PiecewiseLinear SaturationInverseCurve(double saturation_pressure_pa, double q_min_pa,
                                       double q_max_pa, int points);

/// R⁻¹ of any increasing `response` as SaturationInverseCurve builds it.
PiecewiseLinear InverseCurve(const std::function<double(double)>& response, double q_min_pa,
                             double q_max_pa, int points);

/// The calibration file for a fit: gain_pa_per_count = ±1/gain (negative when inverted),
/// offset in raw counts, dead taxels, the crosstalk ratio (triplets on a cylinder;
/// non-symmetric triplets with a scan ghost) or kernel (non-symmetric triplets on a
/// cylinder, its columns wrapping) and,
/// when saturating (or with a monotone response curve), one shared PWL curve R⁻¹ over
/// [−5 %, pwl_range] × the largest coupled load in the recording (the monotone curve
/// extended past its last knot along its last slope).
CalibrationData ToCalibrationData(const CalibrationFit& fit,
                                  const CalibrationFitOptions& options = {});

}  // namespace vtp
