#include "stages/vision/aruco_dictionary.h"

#include <cctype>
#include <utility>

namespace vtp {

namespace {
using cv::aruco::PREDEFINED_DICTIONARY_NAME;
constexpr std::pair<std::string_view, PREDEFINED_DICTIONARY_NAME> kDictionaries[] = {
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

std::string Upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}
}  // namespace

bool ParseArucoDictionary(std::string_view name, PREDEFINED_DICTIONARY_NAME* out) {
  std::string wanted = Upper(name);
  if (wanted.rfind("DICT_", 0) != 0) wanted = "DICT_" + wanted;
  for (const auto& [dict_name, value] : kDictionaries) {
    if (Upper(dict_name) == wanted) {
      *out = value;
      return true;
    }
  }
  return false;
}

std::span<const std::pair<std::string_view, PREDEFINED_DICTIONARY_NAME>> ArucoDictionaries() {
  return kDictionaries;
}

std::string ArucoDictionaryNames() {
  std::string names;
  for (const auto& [dict_name, value] : kDictionaries) {
    if (!names.empty()) names += ", ";
    names += dict_name;
  }
  return names;
}

}  // namespace vtp
