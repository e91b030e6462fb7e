#include "stages/camera_sim/camera_sim_params.h"

#include <opencv2/aruco.hpp>

#include "stages/vision/aruco_dictionary.h"

namespace vtp {

namespace {
void RequireMarkerId(ParamCheck& c, cv::aruco::PREDEFINED_DICTIONARY_NAME dict,
                     const std::string& dict_name, int id, const std::string& field) {
  const int count = cv::aruco::getPredefinedDictionary(dict)->bytesList.rows;
  c.Require(id >= 0 && id < count, field, id,
            "must be an id of " + dict_name + " (0.." + std::to_string(count - 1) + ")");
}
}  // namespace

void CameraSimParams::Check(ParamCheck& c) const {
  cv::aruco::PREDEFINED_DICTIONARY_NAME dict;
  if (ParseArucoDictionary(marker_dictionary, &dict)) {  // else marker_dictionary's rule fails
    RequireMarkerId(c, dict, marker_dictionary, marker_id, "marker_id");
    if (marker_2.id >= 0) RequireMarkerId(c, dict, marker_dictionary, marker_2.id, "marker_2_id");
  }
  for (std::size_t k = 0; k < patches.size(); ++k) {
    const PatchParams& p = patches[k];
    if (p.name.empty()) continue;
    for (std::size_t j = 0; j < k; ++j) {
      c.Require(patches[j].name != p.name, "patch_" + std::to_string(k + 1) + "_name", p.name,
                "must differ from patch_" + std::to_string(j + 1) + "_name");
    }
  }
}

}  // namespace vtp
