#include "stages/marker/apriltag_family_from_aruco.h"

#include <algorithm>

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>

#include "pipeline/config_error.h"

namespace vtp {

AprilTagFamilyFromAruco::AprilTagFamilyFromAruco(const cv::aruco::Dictionary& dictionary,
                                                 const std::string& name)
    : name_(name) {
  const int size = dictionary.markerSize;
  apriltag_family_t* layout = nullptr;
  void (*destroy)(apriltag_family_t*) = nullptr;
  if (size == 4) {
    layout = tag16h5_create();
    destroy = tag16h5_destroy;
  } else if (size == 5) {
    layout = tag25h9_create();
    destroy = tag25h9_destroy;
  } else if (size == 6) {
    layout = tag36h11_create();
    destroy = tag36h11_destroy;
  } else {
    throw ConfigError("dictionary", "dictionary = " + name + ": markers of " +
                                        std::to_string(size) + "x" + std::to_string(size) +
                                        " bits; detector apriltag reads 4x4, 5x5 and 6x6");
  }
  bit_x_.assign(layout->bit_x, layout->bit_x + layout->nbits);
  bit_y_.assign(layout->bit_y, layout->bit_y + layout->nbits);
  const int width_at_border = layout->width_at_border;
  destroy(layout);

  for (int id = 0; id < dictionary.bytesList.rows; ++id) {
    const cv::Mat bits =
        cv::aruco::Dictionary::getBitsFromByteList(dictionary.bytesList.row(id), size);
    std::uint64_t code = 0;
    for (std::size_t i = 0; i < bit_x_.size(); ++i) {
      // libapriltag's cell (x, y) is cv::aruco's bit turned by a half turn (the 36h11 test).
      const int row = size - static_cast<int>(bit_y_[i]), col = size - static_cast<int>(bit_x_[i]);
      code = (code << 1) | (bits.at<std::uint8_t>(row, col) != 0 ? 1u : 0u);
    }
    codes_.push_back(code);
  }
  correctable_bits_ = std::clamp((dictionary.maxCorrectionBits), 0, 2);

  family_ = new apriltag_family_t{};
  family_->ncodes = static_cast<std::uint32_t>(codes_.size());
  family_->codes = codes_.data();
  family_->width_at_border = width_at_border;
  family_->total_width = width_at_border + 2;
  family_->reversed_border = false;
  family_->nbits = static_cast<std::uint32_t>(bit_x_.size());
  family_->bit_x = bit_x_.data();
  family_->bit_y = bit_y_.data();
  family_->h = static_cast<std::uint32_t>(2 * correctable_bits_ + 1);
  family_->name = name_.data();
}

AprilTagFamilyFromAruco::~AprilTagFamilyFromAruco() { delete family_; }

}  // namespace vtp
