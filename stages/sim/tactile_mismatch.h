#pragma once
/// @file
/// The forward model of TactileSim's model-mismatch non-idealities (parameters in
/// tactile_mismatch_params.h), and the state the history-dependent ones keep.
///
/// For P_i, the taxel's mean pressure over its square (tactile_nonidealities.h), in order:
///   area        P_i ← P_i + (s_i² − 1)/24 · L_i, L_i = Σ_{4-neighbours} P_j − 4·P_i:
///               the mean over a centred square of side s_i·pitch, to second order in the
///               field (its Laplacian, from the taxel means); s_i ≤ 1 per taxel
///   hysteresis  m_i ← max(P_i, P_i + (m_i − P_i)·exp(−Δt/τ_h));  P_i ← P_i + h·(m_i − P_i):
///               a load memory that follows loading at once and unloading with τ_h, so an
///               unloading taxel reads high (a static load reads true once τ_h has passed)
///   crosstalk   the symmetric ratio and scan ghost of tactile_nonidealities.h, plus
///               far·(√2/d)³·P_j from every taxel j at d ∈ [√2, 3] pitches and a ghost
///               reaching k ≤ 4 columns back with ghost·decay^(k−1)
///   response    exponential | rational | tanh (SaturationShape)
///   counts      offset_i + drift_i·t + A_i·(1 − exp(−t/τ_s)) + w_i(t) + o_T·T(t)
///               + gain_i·(1 + g_T·T(t))·counts_per_n·pitch²·R
/// with w_i a random walk (σ_w·√Δt a frame, its own stream) and T(t) = 0.7·sin(2πt/P + φ1)
/// + 0.3·sin(2πt/(0.37·P) + φ2) the common-mode temperature. Time runs as the frames are
/// rendered: Δt is the time since the last frame (0 when time goes back).

#include <array>
#include <span>

#include "stages/sim/random.h"
#include "stages/sim/tactile_mismatch_params.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

/// The mismatch part of a simulated array's true calibration.
struct TactileMismatchCalibration {
  bool on = false;  ///< any effect enabled
  SaturationShape shape = SaturationShape::kExponential;
  double hysteresis_ratio = 0;
  double hysteresis_tau_s = 1;
  double walk_counts_per_sqrt_s = 0;
  double settle_tau_s = 300;
  double thermal_offset_counts = 0;
  double thermal_gain = 0;
  double thermal_period_s = 600;
  double thermal_phase_rad[2] = {0, 0};
  double far_ratio = 0;
  double ghost_decay = 0;
  bool has_area = false;
  std::array<double, kMaxTaxels> area_side{};      ///< s_i, 1 = the whole square
  std::array<double, kMaxTaxels> settle_counts{};  ///< A_i
  std::uint64_t walk_seed = 0;

  /// T(t), in [−1, 1].
  double Temperature(double t_s) const;
  /// R(P) of `shape` for p_sat (> 0).
  double Response(double pressure_pa, double saturation_pressure_pa) const;
};

/// Draws the per-taxel parts from `seed` on a stream of their own (so the rest of the
/// calibration's draws do not change). `n` taxels.
TactileMismatchCalibration DrawMismatch(const TactileMismatchParams& p, std::int64_t seed, int n);

/// What the history-dependent effects remember between frames.
struct TactileMismatchState {
  bool started = false;
  double last_t_s = 0;
  std::array<double, kMaxTaxels> memory_pa{};
  std::array<double, kMaxTaxels> walk_counts{};
  Random walk{0};
};

/// Area and hysteresis, in place on `pressure_pa` (rows × cols), advancing `state` to t_s;
/// also steps the random walk. Allocates nothing.
void ApplyMismatchToPressure(const TactileMismatchCalibration& m, int rows, int cols, double t_s,
                             TactileMismatchState& state, std::span<double> pressure_pa,
                             std::span<double> scratch);

}  // namespace vtp
