#include "stages/camera_sim/camera_sim_params.h"

#include <cmath>

#include <opencv2/aruco.hpp>

#include "pipeline/config_error.h"
#include "stages/vision/aruco_dictionary.h"

namespace vtp {

namespace {
void RequireFinite(double value, const std::string& field) {
  Require(std::isfinite(value), field, value, "must be a finite number");
}

void RequireMarkerId(cv::aruco::PREDEFINED_DICTIONARY_NAME dict, const std::string& dict_name,
                     int id, const std::string& field) {
  const int count = cv::aruco::getPredefinedDictionary(dict)->bytesList.rows;
  Require(id >= 0 && id < count, field, id,
          "must be an id of " + dict_name + " (0.." + std::to_string(count - 1) + ")");
}
}  // namespace

void CameraSimParams::Validate() const {
  Require(camera_name.size() <= 24, "camera_name", camera_name, "must be at most 24 characters");
  Require(camera_id >= 0 && camera_id < 1'000'000, "camera_id", camera_id, "must be 0..999999");
  Require(width_px >= 16 && width_px <= 8192, "width_px", width_px, "must be 16..8192");
  Require(height_px >= 16 && height_px <= 8192, "height_px", height_px, "must be 16..8192");
  Require(std::isfinite(focal_length_px) && focal_length_px > 0, "focal_length_px", focal_length_px,
          "must be > 0 px");
  Require(cx_px == -1 || (std::isfinite(cx_px) && cx_px >= 0 && cx_px < width_px), "cx_px", cx_px,
          "must be -1 (centre) or inside the image");
  Require(cy_px == -1 || (std::isfinite(cy_px) && cy_px >= 0 && cy_px < height_px), "cy_px", cy_px,
          "must be -1 (centre) or inside the image");
  const std::pair<const char*, double> distortion[] = {
      {"k1", k1}, {"k2", k2}, {"p1", p1}, {"p2", p2}, {"k3", k3}};
  for (const auto& [name, value] : distortion) {
    Require(std::isfinite(value) && std::abs(value) < 10, name, value,
            "must be finite, |value| < 10");
  }
  RequireFinite(stereo_baseline_m, "stereo_baseline_m");
  Require(!stereo || std::abs(stereo_baseline_m) > 1e-6, "stereo_baseline_m", stereo_baseline_m,
          "must not be 0 with stereo: true");
  Require(std::isfinite(stereo_vergence_rad) && std::abs(stereo_vergence_rad) < M_PI / 2,
          "stereo_vergence_rad", stereo_vergence_rad, "must be in (-pi/2, pi/2)");
  Require(std::isfinite(rate_hz) && rate_hz > 0 && rate_hz <= 10000, "rate_hz", rate_hz,
          "must be in (0, 10000] Hz");
  Require(supersample >= 1 && supersample <= 16, "supersample", supersample, "must be 1..16");
  Require(pool_slots >= 2 && pool_slots <= 1024, "pool_slots", pool_slots, "must be 2..1024");
  Require(std::isfinite(background_level) && background_level >= 0 && background_level <= 255,
          "background_level", background_level, "must be 0..255");
  Require(std::isfinite(noise_sigma) && noise_sigma >= 0 && noise_sigma <= 100, "noise_sigma",
          noise_sigma, "must be 0..100 grey levels");
  Require(std::isfinite(blur_sigma_px) && blur_sigma_px >= 0 && blur_sigma_px <= 20,
          "blur_sigma_px", blur_sigma_px, "must be 0..20 px");
  Require(std::isfinite(gain) && gain > 0 && gain <= 10, "gain", gain, "must be in (0, 10]");
  RequireFinite(offset, "offset");
  Require(std::isfinite(gain_amplitude) && std::abs(gain_amplitude) < gain, "gain_amplitude",
          gain_amplitude, "must be smaller than gain in magnitude (gain(t) stays > 0)");
  RequireFinite(offset_amplitude, "offset_amplitude");
  Require(std::isfinite(illumination_period_s) && illumination_period_s > 0,
          "illumination_period_s", illumination_period_s, "must be > 0 s");

  object.Validate("object_");
  cv::aruco::PREDEFINED_DICTIONARY_NAME dict;
  Require(ParseArucoDictionary(marker_dictionary, &dict), "marker_dictionary", marker_dictionary,
          "must be one of: " + ArucoDictionaryNames());
  RequireMarkerId(dict, marker_dictionary, marker_id, "marker_id");
  Require(std::isfinite(marker_size_m) && marker_size_m > 0 && marker_size_m < 10, "marker_size_m",
          marker_size_m, "must be in (0, 10) m");
  Require(marker_quiet_zone_cells >= 0 && marker_quiet_zone_cells <= 20, "marker_quiet_zone_cells",
          marker_quiet_zone_cells, "must be 0..20");
  RequireFinite(marker_x_m, "marker_x_m");
  RequireFinite(marker_y_m, "marker_y_m");
  RequireFinite(marker_z_m, "marker_z_m");
  RequireFinite(marker_yaw_rad, "marker_yaw_rad");
  if (marker_2.id >= 0) {
    RequireMarkerId(dict, marker_dictionary, marker_2.id, "marker_2_id");
    Require(marker_2.id != marker_id, "marker_2_id", marker_2.id, "must differ from marker_id");
    Require(std::isfinite(marker_2.size_m) && marker_2.size_m > 0 && marker_2.size_m < 10,
            "marker_2_size_m", marker_2.size_m, "must be in (0, 10) m");
    RequireFinite(marker_2.x_m, "marker_2_x_m");
    RequireFinite(marker_2.y_m, "marker_2_y_m");
    RequireFinite(marker_2.z_m, "marker_2_z_m");
    RequireFinite(marker_2.yaw_rad, "marker_2_yaw_rad");
  }
  for (std::size_t k = 0; k < patches.size(); ++k) {
    const PatchParams& p = patches[k];
    if (p.name.empty()) continue;
    const std::string prefix = "patch_" + std::to_string(k + 1) + "_";
    Require(p.name.size() <= 31, prefix + "name", p.name, "must be at most 31 characters");
    for (std::size_t j = 0; j < k; ++j) {
      Require(patches[j].name != p.name, prefix + "name", p.name,
              "must differ from patch_" + std::to_string(j + 1) + "_name");
    }
    Require(p.texture == "random" || p.texture == "checker", prefix + "texture", p.texture,
            "must be one of: random, checker");
    Require(std::isfinite(p.size_m) && p.size_m > 0 && p.size_m < 10, prefix + "size_m", p.size_m,
            "must be in (0, 10) m");
    Require(p.texels >= 2 && p.texels <= 1024, prefix + "texels", p.texels, "must be 2..1024");
    Require(p.attach == "object" || p.attach == "camera", prefix + "attach", p.attach,
            "must be one of: object, camera");
    p.trajectory.Validate(prefix);
  }
}

}  // namespace vtp
