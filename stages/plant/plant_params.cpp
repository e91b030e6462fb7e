#include "stages/plant/plant_params.h"

#include <cmath>
#include <string>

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

bool PlantParams::TubeWallFits(double wall_m) const {
  return std::isfinite(wall_m) && wall_m > 0 && wall_m <= object_radius_m;
}

bool PlantParams::PrismTaperFits(double taper_rad) const {
  return std::isfinite(taper_rad) &&
         std::abs(std::tan(taper_rad)) * object_height_m < 2 * object_radius_m &&
         std::abs(taper_rad) < 1.0;
}

bool PlantParams::ColumnsFitAround(double radius_m) const {
  return !(radius_m > 0) || cols * pitch_m <= 2 * M_PI * radius_m * (1 + 1e-9);
}

bool PlantParams::MassScheduleOrdered(const std::vector<double>& schedule) {
  const auto nonneg = [](double x) { return std::isfinite(x) && x >= 0; };
  for (std::size_t i = 0; i + 1 < schedule.size(); i += 2) {
    if (!nonneg(schedule[i]) || (i > 0 && !(schedule[i] >= schedule[i - 2]))) return false;
    if (!nonneg(schedule[i + 1])) return false;
  }
  return true;
}

}  // namespace vtp
