#include "stages/marker/marker_dictionary.h"

#include <filesystem>
#include <utility>

#include "pipeline/config_error.h"
#include "stages/vision/aruco_dictionary.h"

namespace vtp {

const std::vector<std::string>& PredefinedDictionaryNames() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> names;
    for (const auto& [name, id] : ArucoDictionaries()) names.emplace_back(name);
    return names;
  }();
  return kNames;
}

cv::Ptr<cv::aruco::Dictionary> LoadMarkerDictionary(const std::string& name_or_file,
                                                    const std::string& field) {
  for (const auto& [name, id] : ArucoDictionaries()) {
    if (name == name_or_file) return cv::aruco::getPredefinedDictionary(id);
  }
  if (name_or_file.rfind("DICT_", 0) == 0 || !std::filesystem::is_regular_file(name_or_file)) {
    std::string known;
    for (const std::string& n : PredefinedDictionaryNames())
      known += (known.empty() ? "" : ", ") + n;
    Require(false, field, name_or_file,
            "neither a predefined dictionary (" + known + ") nor a readable dictionary file");
  }
  auto dictionary = cv::makePtr<cv::aruco::Dictionary>();
  bool ok = false;
  try {
    cv::FileStorage fs(name_or_file, cv::FileStorage::READ);
    ok = fs.isOpened() && dictionary->readDictionary(fs.root()) && dictionary->markerSize > 0 &&
         dictionary->bytesList.rows > 0;
  } catch (const cv::Exception& e) {
    Require(false, field, name_or_file, std::string("unreadable dictionary file: ") + e.what());
  }
  Require(ok, field, name_or_file,
          "not a dictionary file (needs nmarkers, markersize and marker_<i> bit strings)");
  return dictionary;
}

std::string AprilTagFamilyFor(std::string_view dictionary) {
  if (dictionary == "DICT_APRILTAG_16h5") return "tag16h5";
  if (dictionary == "DICT_APRILTAG_25h9") return "tag25h9";
  if (dictionary == "DICT_APRILTAG_36h10") return "tag36h10";
  if (dictionary == "DICT_APRILTAG_36h11") return "tag36h11";
  return "";
}

bool AprilTagCanRead(std::string_view dictionary) {
  if (!AprilTagFamilyFor(dictionary).empty() || !dictionary.starts_with("DICT_")) return true;
  return dictionary.starts_with("DICT_4X4_") || dictionary.starts_with("DICT_5X5_") ||
         dictionary.starts_with("DICT_6X6_") || dictionary == "DICT_ARUCO_ORIGINAL";
}

}  // namespace vtp
