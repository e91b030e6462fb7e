#pragma once
/// @file
/// Parameters of TactileSim (stages/sim/tactile_sim.h) and the names its string
/// parameters accept. One struct, so the YAML reader, `vtpipe stages` and the model
/// all read the same names, defaults and docs.

#include <array>
#include <cstdint>
#include <iterator>
#include <string>
#include <string_view>

#include "pipeline/params.h"
#include "stages/sim/tactile_mismatch_params.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

/// The shape of an indenter, and so of its pressure distribution.
enum class IndenterShape : std::uint8_t {
  kNone,    ///< no contact
  kSphere,  ///< Hertz: p0·sqrt(1 − r²/a²), a ∝ F^(1/3)
  kLine,    ///< cylinder or edge: Hertzian across (b ∝ F^(1/2)), uniform along a length
  kPunch,   ///< flat punch: uniform pressure over a disc of fixed radius
};

/// What the primary indenter does over time.
enum class MotionKind : std::uint8_t {
  kNone,              ///< no contact at all (baseline capture)
  kPressHoldRelease,  ///< periodic ramp up, hold, ramp down, rest; optionally on a circle
  kSlide,             ///< press, then slide tangentially at a speed for a distance
  kRoll,              ///< press, then the contact rolls: it moves, but does not slip
  kRotate,            ///< press, then the orientation turns at an angular speed
  kStickSlip,         ///< press; tangential load builds while stuck; slides from onset
  kLoadSteps,         ///< force steps up to the peak at known times
};

/// Allowed values of the string parameters, as the error messages list them.
inline constexpr std::string_view kLayoutNames = "flat, cylinder";
inline constexpr std::string_view kIndenterNames = "sphere, line, punch";
inline constexpr std::string_view kExtraIndenterNames = "none, sphere, line, punch";
inline constexpr std::string_view kMotionNames =
    "press_hold_release, slide, roll, rotate, stick_slip, load_steps, none";

/// Parses a name; false when it is not one of the allowed values.
bool ParseLayout(std::string_view name, TactileLayout& out);
bool ParseIndenter(std::string_view name, IndenterShape& out);  // accepts "none" too
bool ParseMotion(std::string_view name, MotionKind& out);

/// Every contact after the first follows the first one's motion at a fixed offset (a
/// rigid object touching the array at several points); it is off when `indenter` is none.
struct ExtraContactParams {
  std::string indenter = "none";
  double offset_x_m = 0.02;  ///< from the primary contact's centre, along x
  double offset_y_m = 0;
  double force_ratio = 1;  ///< its force as a fraction of the primary contact's
};

struct TactileSimParams {
  // ---- geometry ----
  int rows = 16;
  int cols = 16;
  double pitch_m = 0.005;
  std::string layout = "flat";
  double radius_m = 0;
  int subsamples = 8;
  double rate_hz = 1000;
  std::int64_t seed = 1;
  std::int64_t sensor_id = 0;
  // ---- indenters ----
  std::string indenter = "sphere";
  double peak_force_n = 2.0;
  double contact_radius_m = 0.008;  // sphere, at peak force
  double line_length_m = 0.02;
  double line_half_width_m = 0.002;  // at peak force
  double punch_radius_m = 0.006;
  double orientation_rad = 0;
  std::array<ExtraContactParams, ContactTruth::kMaxContacts - 1> extra{};
  // ---- motion ----
  std::string motion = "press_hold_release";
  double start_x_m = 0;
  double start_y_m = 0;
  double press_period_s = 2.0;
  double path_radius_m = 0.02;
  double path_period_s = 5.0;
  double ramp_s = 0.1;
  double onset_s = 0.5;
  double speed_m_s = 0.01;
  double direction_rad = 0;
  double distance_m = 0.02;
  double angular_speed_rad_s = 1.0;
  double friction_coefficient = 0.5;
  int step_count = 4;
  double step_period_s = 0.5;
  // ---- response and non-idealities ----
  double baseline_counts = 100;
  double counts_per_n = 4000;
  double saturation_pressure_pa = 50e3;
  bool inverted = false;
  double gain_spread = 0.05;
  double offset_spread_counts = 10;
  double coupling_ratio = 0.03;
  double scan_ghost_ratio = 0;
  double noise_counts = 2.0;
  double drift_counts_per_s = 0.5;
  int dead_taxels = 1;
  bool dead_reads_offset = false;
  int stuck_taxels = 0;
  double stuck_counts = 4095;
  bool ideal = false;
  /// Non-idealities the pipeline does not model (off by default; tactile_mismatch.h).
  TactileMismatchParams mismatch;

  template <class V>
  void Visit(V& v) {
    v("rows", rows, "taxel rows (along y, the cylinder's axis)").InRange(1, 32);
    v("cols", cols, "taxel columns (along x; around the circumference on a cylinder)")
        .InRange(1, 32);
    v("pitch_m", pitch_m, "centre-to-centre taxel spacing; each taxel is a pitch × pitch square")
        .Positive()
        .Below(1);
    v("layout", layout, "sensor surface: flat | cylinder (x is arc length, columns wrap)")
        .Satisfies("one of: " + std::string(kLayoutNames), [](const std::string& name) {
          TactileLayout parsed;
          return ParseLayout(name, parsed);
        });
    v("radius_m", radius_m,
      "cylinder radius; 0 wraps the columns exactly once round (cols × pitch = 2π·radius)")
        .NonNegative()
        .Below(100)
        .Satisfies(
            "0 or large enough that the array (cols × pitch_m) fits on the "
            "circumference 2π·radius_m (cylinder)",
            [this](double r) { return ArrayFitsCylinder(r); });
    v("subsamples", subsamples,
      "taxel integration: exact along one axis, n midpoint lines per taxel along the other")
        .InRange(1, 32);
    v("rate_hz", rate_hz, "frame rate").Positive().AtMost(1e6);
    v("seed", seed, "random seed: the same seed gives the same frames");
    v("sensor_id", sensor_id, "TactileFrame.sensor_id of the frames").InRange(0, 0xFFFFFFFFLL);
    v("indenter", indenter, "primary indenter: sphere | line | punch")
        .Satisfies("one of: " + std::string(kIndenterNames), [](const std::string& name) {
          IndenterShape shape;
          return ParseIndenter(name, shape) && shape != IndenterShape::kNone;
        });
    v("peak_force_n", peak_force_n, "primary indenter's normal force while holding")
        .NonNegative()
        .Below(1e4);
    v("contact_radius_m", contact_radius_m, "sphere: Hertz contact radius at peak force")
        .Positive()
        .Below(1);
    v("line_length_m", line_length_m, "line: contact length along its axis (elliptical along)")
        .Positive()
        .Below(1);
    v("line_half_width_m", line_half_width_m, "line: Hertz half-width across, at peak force")
        .Positive()
        .Below(1);
    v("punch_radius_m", punch_radius_m, "punch: radius of the flat face").Positive().Below(1);
    v("orientation_rad", orientation_rad, "line: axis angle from +x at the start").Finite();
    VisitExtra(v);
    v("motion", motion,
      "press_hold_release | slide | roll | rotate | stick_slip | load_steps | none")
        .Satisfies("one of: " + std::string(kMotionNames), [](const std::string& name) {
          MotionKind kind;
          return ParseMotion(name, kind);
        });
    v("start_x_m", start_x_m, "primary contact's start, from the array centre, along x").Finite();
    v("start_y_m", start_y_m, "primary contact's start, from the array centre, along y").Finite();
    v("press_period_s", press_period_s,
      "press_hold_release: one ramp-up, hold, ramp-down, rest cycle (quarters)")
        .Positive();
    v("path_radius_m", path_radius_m, "press_hold_release: radius of the circular path")
        .NonNegative()
        .Below(1);
    v("path_period_s", path_period_s, "press_hold_release: time for one turn of the path")
        .Positive();
    v("ramp_s", ramp_s, "slide, roll, rotate, stick_slip: time to ramp the force up from t = 0")
        .NonNegative();
    v("onset_s", onset_s,
      "when sliding, rolling, rotating, slipping (stick_slip) or the first load step begins")
        .NonNegative();
    v("speed_m_s", speed_m_s, "slide, roll, stick_slip: tangential speed after onset")
        .NonNegative()
        .Below(100);
    v("direction_rad", direction_rad, "slide, roll, stick_slip: direction of motion from +x")
        .Finite();
    v("distance_m", distance_m, "slide, roll, stick_slip: distance travelled, then stop")
        .NonNegative()
        .Below(100);
    v("angular_speed_rad_s", angular_speed_rad_s, "rotate: rate of turn after onset").Finite();
    v("friction_coefficient", friction_coefficient,
      "tangential load / normal force when slipping (truth shear)")
        .InRange(0.0, 10.0);
    v("step_count", step_count, "load_steps: steps of peak_force_n / step_count").InRange(1, 1000);
    v("step_period_s", step_period_s, "load_steps: time between steps").Positive();
    v("baseline_counts", baseline_counts, "mean reading of an unloaded taxel, in ADC counts")
        .Satisfies("in [0, 4095] (12-bit ADC)", [](double c) { return c >= 0 && c <= 4095; });
    v("counts_per_n", counts_per_n, "ADC counts per newton on one taxel, at low load")
        .Positive()
        .Below(1e9);
    v("saturation_pressure_pa", saturation_pressure_pa,
      "response p_sat·(1 − exp(−p/p_sat)); 0 = linear")
        .NonNegative();
    v("inverted", inverted, "counts fall with pressure (raw = 4095 − counts), as on the Myrmex");
    v("gain_spread", gain_spread, "relative standard deviation of the per-taxel gain")
        .InRange(0.0, 0.5);
    v("offset_spread_counts", offset_spread_counts, "standard deviation of per-taxel offsets")
        .InRange(0.0, 1000.0);
    v("coupling_ratio", coupling_ratio,
      "crosstalk: each taxel receives this × its 4 neighbours' pressure")
        .Satisfies("in [0, 0.25): a taxel cannot take more from its 4 neighbours than itself",
                   [](double r) { return r >= 0 && r < 0.25; });
    v("scan_ghost_ratio", scan_ghost_ratio,
      "crosstalk of a row-scanned array: each taxel also receives this × the pressure of the "
      "taxel read just before it, one column back in its row (one-sided)")
        .Satisfies("in [0, 0.25)", [](double r) { return r >= 0 && r < 0.25; })
        .Satisfies(
            "such that 4 × coupling_ratio + scan_ghost_ratio < 1: a taxel cannot take "
            "more from its neighbours than itself",
            [this](double r) { return 4 * coupling_ratio + r < 1; });
    v("noise_counts", noise_counts, "standard deviation of additive noise, in ADC counts")
        .InRange(0.0, 1000.0);
    v("drift_counts_per_s", drift_counts_per_s,
      "baseline drift in counts per second, random sign per taxel")
        .InRange(0.0, 1000.0);
    v("dead_taxels", dead_taxels, "taxels that do not respond (chosen by seed)")
        .Satisfies("in 0..rows × cols", [this](int d) { return d >= 0 && d <= rows * cols; });
    v("dead_reads_offset", dead_reads_offset, "dead taxels read their offset, else 0");
    v("stuck_taxels", stuck_taxels, "taxels stuck at stuck_counts (chosen by seed)")
        .NonNegative()
        .Satisfies("such that dead_taxels + stuck_taxels <= rows × cols",
                   [this](int s) { return dead_taxels + s <= rows * cols; });
    v("stuck_counts", stuck_counts, "raw reading of a stuck taxel")
        .Satisfies("in [0, 4095] (12-bit ADC)", [](double c) { return c >= 0 && c <= 4095; });
    v("ideal", ideal,
      "switch every non-ideality off (spread, nonlinearity, crosstalk, noise, drift, faults, "
      "and the model-mismatch ones)");
    mismatch.Visit(v);
  }
  /// The crosstalk a taxel receives, over all its neighbours, must stay below its own.
  void Check(ParamCheck& c) const;
  /// With `mismatch.nonideal` lab: every mismatch parameter at its lab value, and the scan
  /// ghost at 2 % (a row-scanned array; `vtpipe calibrate` does not fit a ghost).
  void ApplyNonidealPreset();
  /// Sets every non-ideality to off (what `ideal: true` means), leaving `ideal` itself.
  void SwitchOffNonidealities();

 private:
  bool ArrayFitsCylinder(double radius_m) const;
  template <class V>
  void VisitExtra(V& v) {
    static constexpr std::string_view kNames[][4] = {
        {"indenter_2", "offset_x_2_m", "offset_y_2_m", "force_ratio_2"},
        {"indenter_3", "offset_x_3_m", "offset_y_3_m", "force_ratio_3"},
        {"indenter_4", "offset_x_4_m", "offset_y_4_m", "force_ratio_4"},
    };
    static_assert(std::size(kNames) == std::tuple_size_v<decltype(extra)>);
    for (std::size_t k = 0; k < extra.size(); ++k) {
      v(kNames[k][0], extra[k].indenter, "another contact point: none | sphere | line | punch")
          .Satisfies("one of: " + std::string(kExtraIndenterNames), [](const std::string& name) {
            IndenterShape shape;
            return ParseIndenter(name, shape);
          });
      v(kNames[k][1], extra[k].offset_x_m, "its offset from the primary contact, along x").Finite();
      v(kNames[k][2], extra[k].offset_y_m, "its offset from the primary contact, along y").Finite();
      v(kNames[k][3], extra[k].force_ratio, "its force / the primary contact's force")
          .InRange(0.0, 100.0);
    }
  }
};

}  // namespace vtp
