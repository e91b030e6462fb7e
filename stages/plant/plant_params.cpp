#include "stages/plant/plant_params.h"

#include <cmath>
#include <string>

#include "pipeline/config_error.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

bool ParsePlantObject(std::string_view name, PlantObjectShape& out) {
  if (name == "cylinder") {
    out = PlantObjectShape::kCylinder;
  } else if (name == "tube") {
    out = PlantObjectShape::kTube;
  } else if (name == "cup") {
    out = PlantObjectShape::kCup;
  } else if (name == "prism") {
    out = PlantObjectShape::kPrism;
  } else {
    return false;
  }
  return true;
}

bool ParseFingertip(std::string_view name, FingertipShape& out) {
  if (name == "flat") {
    out = FingertipShape::kFlat;
  } else if (name == "cylinder") {
    out = FingertipShape::kCylinder;
  } else {
    return false;
  }
  return true;
}

void PlantParams::Validate() const {
  const std::string positive = "must be a finite number > 0";
  const std::string non_negative = "must be a finite number >= 0";
  auto pos = [&](double x) { return std::isfinite(x) && x > 0; };
  auto nonneg = [&](double x) { return std::isfinite(x) && x >= 0; };
  Require(pos(control_rate_hz), "control_rate_hz", control_rate_hz, positive);
  Require(tactile_every >= 1, "tactile_every", tactile_every, "must be >= 1");
  Require(object_pose_every >= 1, "object_pose_every", object_pose_every, "must be >= 1");
  PlantObjectShape shape{};
  Require(ParsePlantObject(object, shape), "object", object,
          "must be one of: " + std::string(kPlantObjectNames));
  Require(pos(object_radius_m), "object_radius_m", object_radius_m, positive);
  Require(pos(object_height_m), "object_height_m", object_height_m, positive);
  if (shape == PlantObjectShape::kTube) {
    Require(pos(tube_wall_m) && tube_wall_m <= object_radius_m, "tube_wall_m", tube_wall_m,
            "must be > 0 and at most object_radius_m");
  }
  if (shape == PlantObjectShape::kPrism) {
    Require(std::isfinite(prism_taper_rad) &&
                std::abs(std::tan(prism_taper_rad)) * object_height_m < 2 * object_radius_m &&
                std::abs(prism_taper_rad) < 1.0,
            "prism_taper_rad", prism_taper_rad,
            "must keep both end faces wider than 0 (|tan| · height < 2 · object_radius_m)");
    Require(pos(prism_face_stiffness_pa_m), "prism_face_stiffness_pa_m", prism_face_stiffness_pa_m,
            positive);
    Require(fingertip == "flat", "fingertip", fingertip,
            "must be flat with object: prism (face contacts on a cylindrical fingertip are not "
            "modelled)");
  }
  Require(pos(object_density_kg_m3), "object_density_kg_m3", object_density_kg_m3, positive);
  Require(nonneg(added_mass_kg), "added_mass_kg", added_mass_kg, non_negative);
  Require(std::isfinite(pour_s) && pour_s >= 0, "pour_s", pour_s, "must be finite and >= 0 s");
  Require(added_mass_schedule.size() % 2 == 0, "added_mass_schedule", added_mass_schedule.size(),
          "must hold pairs time_s, kg (an even count of numbers)");
  for (std::size_t i = 0; i + 1 < added_mass_schedule.size(); i += 2) {
    const std::string at = "added_mass_schedule[" + std::to_string(i) + "]";
    Require(nonneg(added_mass_schedule[i]) &&
                (i == 0 || added_mass_schedule[i] >= added_mass_schedule[i - 2]),
            at, added_mass_schedule[i], "times must be >= 0 and non-decreasing");
    Require(nonneg(added_mass_schedule[i + 1]),
            "added_mass_schedule[" + std::to_string(i + 1) + "]", added_mass_schedule[i + 1],
            non_negative);
  }
  Require(pos(cup_mass_kg), "cup_mass_kg", cup_mass_kg, positive);
  Require(pos(cup_wall_stiffness_n_m), "cup_wall_stiffness_n_m", cup_wall_stiffness_n_m, positive);
  Require(pos(cup_crush_deflection_m), "cup_crush_deflection_m", cup_crush_deflection_m, positive);
  for (const auto& [name, value] : {std::pair{"mount_x_m", mount_x_m},
                                    {"mount_y_m", mount_y_m},
                                    {"tool_x_m", tool_x_m},
                                    {"tool_y_m", tool_y_m},
                                    {"tool_z_m", tool_z_m},
                                    {"tool_roll_rad", tool_roll_rad},
                                    {"tool_pitch_rad", tool_pitch_rad},
                                    {"tool_yaw_rad", tool_yaw_rad}}) {
    Require(std::isfinite(value), name, value, "must be finite");
  }
  Require(pos(max_opening_m), "max_opening_m", max_opening_m, positive);
  Require(nonneg(opening_m) && opening_m <= max_opening_m, "opening_m", opening_m,
          "must be in [0, max_opening_m]");
  FingertipShape tip{};
  Require(ParseFingertip(fingertip, tip), "fingertip", fingertip,
          "must be one of: " + std::string(kFingertipNames));
  Require(nonneg(fingertip_radius_m) && fingertip_radius_m < 1, "fingertip_radius_m",
          fingertip_radius_m, "must be in [0, 1) m");
  if (tip == FingertipShape::kCylinder && fingertip_radius_m > 0) {
    Require(cols * pitch_m <= 2 * M_PI * fingertip_radius_m * (1 + 1e-9), "fingertip_radius_m",
            fingertip_radius_m,
            "the columns (cols × pitch_m) must fit on the circumference 2π·radius; 0 wraps "
            "them exactly once");
  }
  Require(pos(contact_stiffness_n_m), "contact_stiffness_n_m", contact_stiffness_n_m, positive);
  Require(pos(tangential_stiffness_n_m), "tangential_stiffness_n_m", tangential_stiffness_n_m,
          positive);
  Require(nonneg(friction_coefficient), "friction_coefficient", friction_coefficient, non_negative);
  Require(nonneg(gravity_m_s2), "gravity_m_s2", gravity_m_s2, non_negative);
  Require(rows >= 1 && cols >= 1 && rows * cols <= kMaxTaxels, "rows", rows,
          "rows × cols must be in [1, " + std::to_string(kMaxTaxels) + "]");
  Require(pos(pitch_m) && rows * pitch_m < 1 && cols * pitch_m < 1, "pitch_m", pitch_m,
          "must be > 0, with the array under 1 m a side");
  Require(pos(line_half_width_m) && line_half_width_m < 1, "line_half_width_m", line_half_width_m,
          "must be in (0, 1) m");
  Require(pos(reference_force_n) && reference_force_n < 1e4, "reference_force_n", reference_force_n,
          "must be in (0, 1e4) N");
}

}  // namespace vtp
