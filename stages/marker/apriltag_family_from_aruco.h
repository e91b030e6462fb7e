#pragma once
/// @file
/// A libapriltag family made from any 4x4, 5x5 or 6x6 cv::aruco dictionary (DICT_6X6_250,
/// a dictionary YAML, ...), so libapriltag's quad finder and decoder read ArUco markers.
///
/// libapriltag reads a code's bits at fixed cells (bit_x, bit_y, from the outer corner of
/// the black border) and rotates a code by shifting it a quarter of its bits, so the cells
/// must come in four quarter-turn groups. tag16h5, tag25h9 and tag36h11 have such layouts
/// for 4x4, 5x5 and 6x6 interiors; their layout is reused, and each ArUco marker's bits
/// (1 = white; libapriltag's cell (x, y) is cv::aruco's bit (n − y, n − x), a half turn,
/// as OpenCV's copy of tag36h11 shows) are packed in that order.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/aruco.hpp>

struct apriltag_family;

namespace vtp {

class AprilTagFamilyFromAruco {
 public:
  /// Throws ConfigError (field "dictionary", naming `name`) for a marker size other than
  /// 4, 5 or 6.
  AprilTagFamilyFromAruco(const cv::aruco::Dictionary& dictionary, const std::string& name);
  ~AprilTagFamilyFromAruco();
  AprilTagFamilyFromAruco(const AprilTagFamilyFromAruco&) = delete;
  AprilTagFamilyFromAruco& operator=(const AprilTagFamilyFromAruco&) = delete;

  apriltag_family* family() { return family_; }
  /// The code of marker `id`, bit i (from the most significant) at cell (bit_x[i], bit_y[i]).
  std::uint64_t code(int id) const { return codes_[static_cast<std::size_t>(id)]; }
  /// Bits libapriltag may correct: at most 2, and less than half the dictionary's distance.
  int correctable_bits() const { return correctable_bits_; }

 private:
  apriltag_family* family_ = nullptr;
  std::vector<std::uint64_t> codes_;
  std::vector<std::uint32_t> bit_x_, bit_y_;
  std::string name_;
  int correctable_bits_ = 0;
};

}  // namespace vtp
