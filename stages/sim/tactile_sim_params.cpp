#include "stages/sim/tactile_sim_params.h"

#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "pipeline/config_error.h"

namespace vtp {

bool ParseLayout(std::string_view name, TactileLayout& out) {
  if (name == "flat") {
    out = TactileLayout::kFlat;
  } else if (name == "cylinder") {
    out = TactileLayout::kCylinder;
  } else {
    return false;
  }
  return true;
}

bool ParseIndenter(std::string_view name, IndenterShape& out) {
  if (name == "none") {
    out = IndenterShape::kNone;
  } else if (name == "sphere") {
    out = IndenterShape::kSphere;
  } else if (name == "line") {
    out = IndenterShape::kLine;
  } else if (name == "punch") {
    out = IndenterShape::kPunch;
  } else {
    return false;
  }
  return true;
}

bool ParseMotion(std::string_view name, MotionKind& out) {
  static constexpr std::pair<std::string_view, MotionKind> kMotions[] = {
      {"press_hold_release", MotionKind::kPressHoldRelease},
      {"slide", MotionKind::kSlide},
      {"roll", MotionKind::kRoll},
      {"rotate", MotionKind::kRotate},
      {"stick_slip", MotionKind::kStickSlip},
      {"load_steps", MotionKind::kLoadSteps},
      {"none", MotionKind::kNone},
  };
  for (const auto& [motion_name, kind] : kMotions) {
    if (name == motion_name) {
      out = kind;
      return true;
    }
  }
  return false;
}

namespace {

std::string OneOf(std::string_view names) { return "must be one of: " + std::string(names); }

void RequireFinite(double value, const std::string& field) {
  Require(std::isfinite(value), field, value, "must be a finite number");
}

}  // namespace

void TactileSimParams::SwitchOffNonidealities() {
  gain_spread = 0;
  offset_spread_counts = 0;
  saturation_pressure_pa = 0;
  coupling_ratio = 0;
  scan_ghost_ratio = 0;
  noise_counts = 0;
  drift_counts_per_s = 0;
  dead_taxels = 0;
  stuck_taxels = 0;
}

void TactileSimParams::Validate() const {
  Require(rows >= 1 && rows <= 32, "rows", rows, "must be 1..32");
  Require(cols >= 1 && cols <= 32, "cols", cols, "must be 1..32");
  Require(pitch_m > 0 && pitch_m < 1, "pitch_m", pitch_m, "must be in (0, 1) m");
  TactileLayout parsed_layout;
  Require(ParseLayout(layout, parsed_layout), "layout", layout, OneOf(kLayoutNames));
  Require(radius_m >= 0 && radius_m < 100, "radius_m", radius_m, "must be in [0, 100) m");
  if (parsed_layout == TactileLayout::kCylinder && radius_m > 0) {
    std::ostringstream rule;
    rule << "the array (cols × pitch_m = " << cols * pitch_m
         << " m) must fit on the circumference 2π·radius_m; 0 wraps it exactly once";
    Require(cols * pitch_m <= 2 * M_PI * radius_m * (1 + 1e-9), "radius_m", radius_m, rule.str());
  }
  Require(subsamples >= 1 && subsamples <= 32, "subsamples", subsamples, "must be 1..32");
  Require(rate_hz > 0 && rate_hz <= 1e6, "rate_hz", rate_hz, "must be in (0, 1e6] Hz");
  Require(sensor_id >= 0 && sensor_id <= 0xFFFFFFFFLL, "sensor_id", sensor_id,
          "must be in 0..4294967295");

  IndenterShape shape;
  Require(ParseIndenter(indenter, shape) && shape != IndenterShape::kNone, "indenter", indenter,
          OneOf(kIndenterNames));
  Require(peak_force_n >= 0 && peak_force_n < 1e4, "peak_force_n", peak_force_n,
          "must be in [0, 1e4) N");
  Require(contact_radius_m > 0 && contact_radius_m < 1, "contact_radius_m", contact_radius_m,
          "must be in (0, 1) m");
  Require(line_length_m > 0 && line_length_m < 1, "line_length_m", line_length_m,
          "must be in (0, 1) m");
  Require(line_half_width_m > 0 && line_half_width_m < 1, "line_half_width_m", line_half_width_m,
          "must be in (0, 1) m");
  Require(punch_radius_m > 0 && punch_radius_m < 1, "punch_radius_m", punch_radius_m,
          "must be in (0, 1) m");
  RequireFinite(orientation_rad, "orientation_rad");
  for (std::size_t k = 0; k < extra.size(); ++k) {
    const std::string n = std::to_string(k + 2);
    Require(ParseIndenter(extra[k].indenter, shape), "indenter_" + n, extra[k].indenter,
            OneOf(kExtraIndenterNames));
    RequireFinite(extra[k].offset_x_m, "offset_x_" + n + "_m");
    RequireFinite(extra[k].offset_y_m, "offset_y_" + n + "_m");
    Require(extra[k].force_ratio >= 0 && extra[k].force_ratio <= 100, "force_ratio_" + n,
            extra[k].force_ratio, "must be in [0, 100]");
  }

  MotionKind kind;
  Require(ParseMotion(motion, kind), "motion", motion, OneOf(kMotionNames));
  RequireFinite(start_x_m, "start_x_m");
  RequireFinite(start_y_m, "start_y_m");
  Require(press_period_s > 0, "press_period_s", press_period_s, "must be > 0");
  Require(path_radius_m >= 0 && path_radius_m < 1, "path_radius_m", path_radius_m,
          "must be in [0, 1) m");
  Require(path_period_s > 0, "path_period_s", path_period_s, "must be > 0");
  Require(ramp_s >= 0 && std::isfinite(ramp_s), "ramp_s", ramp_s, "must be >= 0");
  Require(onset_s >= 0 && std::isfinite(onset_s), "onset_s", onset_s, "must be >= 0");
  Require(speed_m_s >= 0 && speed_m_s < 100, "speed_m_s", speed_m_s, "must be in [0, 100) m/s");
  RequireFinite(direction_rad, "direction_rad");
  Require(distance_m >= 0 && distance_m < 100, "distance_m", distance_m, "must be in [0, 100) m");
  RequireFinite(angular_speed_rad_s, "angular_speed_rad_s");
  Require(friction_coefficient >= 0 && friction_coefficient <= 10, "friction_coefficient",
          friction_coefficient, "must be in [0, 10]");
  Require(step_count >= 1 && step_count <= 1000, "step_count", step_count, "must be 1..1000");
  Require(step_period_s > 0, "step_period_s", step_period_s, "must be > 0");

  Require(baseline_counts >= 0 && baseline_counts <= 4095, "baseline_counts", baseline_counts,
          "must be in [0, 4095] (12-bit ADC)");
  Require(counts_per_n > 0 && counts_per_n < 1e9, "counts_per_n", counts_per_n,
          "must be in (0, 1e9)");
  Require(saturation_pressure_pa >= 0 && std::isfinite(saturation_pressure_pa),
          "saturation_pressure_pa", saturation_pressure_pa, "must be >= 0 (0 = linear)");
  Require(gain_spread >= 0 && gain_spread <= 0.5, "gain_spread", gain_spread,
          "must be in [0, 0.5] (relative standard deviation)");
  Require(offset_spread_counts >= 0 && offset_spread_counts <= 1000, "offset_spread_counts",
          offset_spread_counts, "must be in [0, 1000]");
  Require(coupling_ratio >= 0 && coupling_ratio < 0.25, "coupling_ratio", coupling_ratio,
          "must be in [0, 0.25): a taxel cannot take more from its 4 neighbours than itself");
  Require(scan_ghost_ratio >= 0 && scan_ghost_ratio < 0.25, "scan_ghost_ratio", scan_ghost_ratio,
          "must be in [0, 0.25)");
  Require(4 * coupling_ratio + scan_ghost_ratio < 1, "scan_ghost_ratio", scan_ghost_ratio,
          "with 4 × coupling_ratio must stay below 1: a taxel cannot take more from its "
          "neighbours than itself");
  Require(noise_counts >= 0 && noise_counts <= 1000, "noise_counts", noise_counts,
          "must be in [0, 1000]");
  Require(drift_counts_per_s >= 0 && drift_counts_per_s <= 1000, "drift_counts_per_s",
          drift_counts_per_s, "must be in [0, 1000]");
  Require(dead_taxels >= 0 && dead_taxels <= rows * cols, "dead_taxels", dead_taxels,
          "must be in 0..rows × cols");
  Require(stuck_taxels >= 0 && dead_taxels + stuck_taxels <= rows * cols, "stuck_taxels",
          stuck_taxels, "must be >= 0, with dead_taxels + stuck_taxels <= rows × cols");
  Require(stuck_counts >= 0 && stuck_counts <= 4095, "stuck_counts", stuck_counts,
          "must be in [0, 4095] (12-bit ADC)");
}

}  // namespace vtp
