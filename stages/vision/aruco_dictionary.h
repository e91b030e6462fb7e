#pragma once
/// @file
/// cv::aruco predefined dictionaries by name ("DICT_4X4_50" ... "DICT_APRILTAG_36h11",
/// "DICT_ARUCO_ORIGINAL"; case-insensitive, the "DICT_" prefix optional).

#include <span>
#include <string>
#include <string_view>
#include <utility>

#include <opencv2/aruco.hpp>

namespace vtp {

/// The PREDEFINED_DICTIONARY_NAME value for `name`; false when unknown.
bool ParseArucoDictionary(std::string_view name, cv::aruco::PREDEFINED_DICTIONARY_NAME* out);
/// Every accepted name, comma separated, for error messages.
std::string ArucoDictionaryNames();

/// The predefined dictionaries, canonical name and value, in OpenCV's order.
std::span<const std::pair<std::string_view, cv::aruco::PREDEFINED_DICTIONARY_NAME>>
ArucoDictionaries();

}  // namespace vtp
