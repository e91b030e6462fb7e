#pragma once
/// @file
/// How TactileSim turns pressure into raw counts, with the true value of every
/// calibration parameter, so that tests (and `vtpipe calibrate`'s) can check what a
/// calibration recovers. TactileSimModel::TrueCalibration() returns it.
///
/// For P_i, the pressure on taxel i averaged over its square (Pa), the raw reading is
///   P'_i  = P_i + coupling_ratio · Σ_{4-neighbours j} P_j                  crosstalk
///               + scan_ghost_ratio · P_{i−1}     (i − 1: column − 1, same row; none at 0)
///   R(P') = p_sat · (1 − exp(−P'/p_sat))       (R = P' when p_sat = 0)     nonlinearity
///   c_i   = offset_i + drift_i · t + gain_i · counts_per_n · pitch² · R(P'_i)
///   raw_i = clip(round(c_i + noise_counts · N(0, 1)), 0, 4095)             12-bit ADC
///   raw_i = 4095 − raw_i                        when inverted (Myrmex-style)
/// and a dead or stuck taxel reads fault_counts[i] whatever the load. Neighbours are the
/// taxels up, down, left and right; on a cylinder whose columns go all the way round,
/// the first and last columns are neighbours. The scan ghost is the one-sided crosstalk of
/// a row-by-row multiplexed array read through one ADC (as on the Myrmex): the sample-and-
/// hold and the multiplexer's capacitance keep a fraction of the taxel read just before, so
/// each reading carries some of its predecessor along the row. The first column has no
/// predecessor in its row (the row change settles longer) and the ghost does not wrap. counts_per_n
/// is counts per newton on one taxel at low load: pitch² · P_i is the taxel's force.
///
/// The model-mismatch effects (tactile_mismatch.h: saturation of another shape, hysteresis,
/// random-walk and settling drift, area spread, common-mode temperature, far and longer
/// one-sided crosstalk) come on top when their parameters are set; all are off by default.

#include <array>
#include <cstdint>
#include <span>

#include "stages/sim/random.h"
#include "stages/sim/tactile_mismatch.h"
#include "stages/sim/tactile_sim_params.h"

namespace vtp {

enum class TaxelFault : std::uint8_t {
  kNone,
  kDead,   ///< does not respond: reads 0, or its offset with dead_reads_offset
  kStuck,  ///< reads stuck_counts
};

/// Largest raw reading of the 12-bit ADC.
inline constexpr double kAdcMaxCounts = 4095;

/// The true calibration of a simulated array. Arrays are indexed row-major
/// (r · cols + c); entries past rows × cols are unused.
struct TactileSimCalibration {
  int rows = 0;
  int cols = 0;
  double pitch_m = 0;
  bool wraps_columns = false;  ///< crosstalk couples the first and last columns
  double counts_per_n = 0;
  double saturation_pressure_pa = 0;  ///< p_sat; 0 = linear
  double coupling_ratio = 0;
  double scan_ghost_ratio = 0;  ///< taxel (r, c) reads this × taxel (r, c − 1)
  double noise_counts = 0;
  bool inverted = false;
  std::array<double, kMaxTaxels> gain{};           ///< relative, mean 1
  std::array<double, kMaxTaxels> offset_counts{};  ///< unloaded reading at t = 0
  std::array<double, kMaxTaxels> drift_counts_per_s{};
  std::array<TaxelFault, kMaxTaxels> fault{};
  std::array<float, kMaxTaxels> fault_counts{};  ///< raw reading of a faulty taxel
  int dead_count = 0;
  std::array<std::int32_t, kMaxTaxels> dead_taxels{};  ///< first dead_count entries
  int stuck_count = 0;
  std::array<std::int32_t, kMaxTaxels> stuck_taxels{};  ///< first stuck_count entries
  TactileMismatchCalibration mismatch;  ///< the model-mismatch effects (off by default)

  int size() const { return rows * cols; }
  /// R(P): the nonlinearity, in Pa.
  double Response(double pressure_pa) const;
  /// c_i for a coupled pressure P'_i (before noise, rounding, clipping, inversion).
  double Counts(int taxel, double coupled_pressure_pa, double t_s) const;
  /// The noiseless raw reading for a coupled pressure P'_i, faults included.
  float NoiselessRaw(int taxel, double coupled_pressure_pa, double t_s) const;
  bool has_coupling() const {
    return coupling_ratio > 0 || scan_ghost_ratio > 0 || mismatch.far_ratio > 0;
  }
  /// Applies the coupling matrix: coupled[i] = P_i + ratio · Σ neighbours + ghost · P_{i−1}.
  void Couple(std::span<const double> pressure_pa, std::span<double> coupled_pa) const;
  /// Σ (√2/d)³ · P_j over the taxels j at d ∈ [√2, 3] pitches from (r, c).
  double FarNeighbours(std::span<const double> pressure_pa, int r, int c) const;
};

/// Draws a calibration from `p` (its seed; gains, offsets, drift signs and faults),
/// for the grid `rows × cols`. The draws do not depend on the spreads' values, so
/// changing one spread changes nothing else.
TactileSimCalibration DrawCalibration(const TactileSimParams& p, bool wraps_columns);

/// Fills raw[i] for each taxel from its mean pressure, as the file comment says;
/// `coupled_pa` is scratch of at least rows × cols. Allocates nothing.
void RenderRawCounts(const TactileSimCalibration& cal, std::span<const double> pressure_pa,
                     double t_s, Random& noise, std::span<double> coupled_pa, std::span<float> raw);

/// The same with the history-dependent mismatch effects (hysteresis, random walk) kept in
/// `state`; `pressure_pa` is modified (area, hysteresis). Without mismatch effects it is
/// RenderRawCounts exactly.
void RenderRawCountsWithState(const TactileSimCalibration& cal, std::span<double> pressure_pa,
                              double t_s, Random& noise, TactileMismatchState& state,
                              std::span<double> coupled_pa, std::span<float> raw);

}  // namespace vtp
