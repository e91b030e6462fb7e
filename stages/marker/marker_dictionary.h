#pragma once
/// @file
/// Marker dictionaries by name: OpenCV's predefined ones ("DICT_6X6_250",
/// "DICT_APRILTAG_36h11", ...) or a custom dictionary file in OpenCV's YAML form
/// (nmarkers, markersize, marker_<i>: "0101..."; see ../shared/data/aruco-tutorial).

#include <string>
#include <string_view>
#include <vector>

#include <opencv2/aruco.hpp>

namespace vtp {

/// The dictionary named `name_or_file`: a predefined DICT_* name, else a YAML file path.
/// Throws ConfigError (field `field`) naming the value when it is neither.
cv::Ptr<cv::aruco::Dictionary> LoadMarkerDictionary(const std::string& name_or_file,
                                                    const std::string& field = "dictionary");

/// libapriltag's family for a DICT_APRILTAG_* name ("tag36h11"), or "" for any other.
std::string AprilTagFamilyFor(std::string_view dictionary);

/// Whether detector apriltag can read `dictionary`: a DICT_APRILTAG_* family, a predefined
/// 4x4, 5x5 or 6x6 dictionary, or a file (its size is checked when it is loaded).
bool AprilTagCanRead(std::string_view dictionary);

/// Every predefined dictionary name, for error messages and docs.
const std::vector<std::string>& PredefinedDictionaryNames();

}  // namespace vtp
