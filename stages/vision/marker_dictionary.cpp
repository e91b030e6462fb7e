#include "stages/vision/marker_dictionary.h"

#include <filesystem>
#include <utility>

#include "pipeline/config_error.h"

namespace vtp {

namespace {

using cv::aruco::PREDEFINED_DICTIONARY_NAME;

const std::vector<std::pair<std::string, PREDEFINED_DICTIONARY_NAME>>& Predefined() {
  static const std::vector<std::pair<std::string, PREDEFINED_DICTIONARY_NAME>> kAll = {
      {"DICT_4X4_50", cv::aruco::DICT_4X4_50},
      {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
      {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
      {"DICT_4X4_1000", cv::aruco::DICT_4X4_1000},
      {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
      {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
      {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
      {"DICT_5X5_1000", cv::aruco::DICT_5X5_1000},
      {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
      {"DICT_6X6_100", cv::aruco::DICT_6X6_100},
      {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
      {"DICT_6X6_1000", cv::aruco::DICT_6X6_1000},
      {"DICT_7X7_50", cv::aruco::DICT_7X7_50},
      {"DICT_7X7_100", cv::aruco::DICT_7X7_100},
      {"DICT_7X7_250", cv::aruco::DICT_7X7_250},
      {"DICT_7X7_1000", cv::aruco::DICT_7X7_1000},
      {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL},
      {"DICT_APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5},
      {"DICT_APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9},
      {"DICT_APRILTAG_36h10", cv::aruco::DICT_APRILTAG_36h10},
      {"DICT_APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11},
  };
  return kAll;
}

}  // namespace

const std::vector<std::string>& PredefinedDictionaryNames() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> names;
    for (const auto& [name, id] : Predefined()) names.push_back(name);
    return names;
  }();
  return kNames;
}

cv::Ptr<cv::aruco::Dictionary> LoadMarkerDictionary(const std::string& name_or_file,
                                                    const std::string& field) {
  for (const auto& [name, id] : Predefined()) {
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

}  // namespace vtp
