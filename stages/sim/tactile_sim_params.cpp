#include "stages/sim/tactile_sim_params.h"

#include <cmath>
#include <string>
#include <utility>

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
  const std::string preset = mismatch.nonideal;
  mismatch = TactileMismatchParams{};
  mismatch.nonideal = preset;
}

void TactileSimParams::Check(ParamCheck& c) const {
  double ghost = 0, reach = 1;
  for (int k = 0; k < 4; ++k, reach *= mismatch.scan_ghost_decay) ghost += scan_ghost_ratio * reach;
  const double total = 4 * coupling_ratio + ghost +
                       mismatch.coupling_far_ratio * TactileMismatchParams::FarWeightSum();
  c.Require(total < 1, "coupling_far_ratio", mismatch.coupling_far_ratio,
            "4 × coupling_ratio + the scan ghost over the columns it reaches + "
            "coupling_far_ratio × " +
                std::to_string(TactileMismatchParams::FarWeightSum()) +
                " must stay below 1: a taxel cannot take more from its neighbours than itself");
}

void TactileSimParams::ApplyNonidealPreset() {
  if (mismatch.nonideal != "lab") return;
  mismatch = TactileMismatchParams::Lab();
  scan_ghost_ratio = 0.02;
}

bool TactileSimParams::ArrayFitsCylinder(double radius) const {
  TactileLayout parsed_layout;
  if (!ParseLayout(layout, parsed_layout) || parsed_layout != TactileLayout::kCylinder ||
      !(radius > 0)) {
    return true;
  }
  return cols * pitch_m <= 2 * M_PI * radius * (1 + 1e-9);
}

}  // namespace vtp
