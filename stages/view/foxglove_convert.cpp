// Images and transforms (foxglove_convert.h); the annotations are in foxglove_annotations.cpp.
#include "stages/view/foxglove_convert.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>

namespace vtp::view {
namespace {

constexpr std::int64_t kNsPerSecond = 1'000'000'000;

bool Fail(std::string* why, std::string reason) {
  if (why != nullptr) *why = std::move(reason);
  return false;
}

bool AllFinite(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) {
  return q.coeffs().allFinite() && t.allFinite();
}

// Appends one transform; false (with why) when ToFrameTransform refuses it.
bool AddTransform(const Pose3& X, std::int64_t stamp_unix_ns, std::string_view parent,
                  std::string_view child, foxglove::FrameTransforms* out, std::string* why) {
  foxglove::FrameTransform transform;
  if (!ToFrameTransform(X.rotation, X.translation_m, stamp_unix_ns, parent, child, &transform,
                        why)) {
    return false;
  }
  *out->add_transforms() = std::move(transform);
  return true;
}

// The IEEE 754 bits of `value`, least significant byte first (on any host).
void AppendFloatLittleEndian(float value, std::string& bytes) {
  static_assert(sizeof(float) == 4 && std::numeric_limits<float>::is_iec559);
  std::uint32_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<char>((bits >> (8 * i)) & 0xFFu));
}

}  // namespace

void SetTimestamp(std::int64_t stamp_unix_ns, google::protobuf::Timestamp* out) {
  std::int64_t seconds = stamp_unix_ns / kNsPerSecond;
  std::int64_t nanos = stamp_unix_ns % kNsPerSecond;
  if (nanos < 0) {
    nanos += kNsPerSecond;
    seconds -= 1;
  }
  out->set_seconds(seconds);
  out->set_nanos(static_cast<std::int32_t>(nanos));
}

std::array<std::uint8_t, 3> ColorMapRgb(double fraction) {
  // Viridis (matplotlib's perceptually uniform map) at fractions 0, 1/8, …, 1.
  static constexpr std::array<std::array<std::uint8_t, 3>, 9> kStops = {{{68, 1, 84},
                                                                         {72, 40, 120},
                                                                         {62, 73, 137},
                                                                         {49, 104, 142},
                                                                         {38, 130, 142},
                                                                         {31, 158, 137},
                                                                         {53, 183, 121},
                                                                         {110, 206, 88},
                                                                         {253, 231, 37}}};
  if (!(fraction > 0)) return kStops.front();  // also NaN
  if (fraction >= 1) return kStops.back();
  const double scaled = fraction * static_cast<double>(kStops.size() - 1);
  const auto below = static_cast<std::size_t>(scaled);
  const double t = scaled - static_cast<double>(below);
  std::array<std::uint8_t, 3> rgb{};
  for (std::size_t c = 0; c < 3; ++c) {
    const double a = kStops[below][c];
    const double b = kStops[below + 1][c];
    rgb[c] = static_cast<std::uint8_t>(std::lround(a + t * (b - a)));
  }
  return rgb;
}

bool TactileFrameToRawImage(const TactileFrame& frame, std::int64_t stamp_unix_ns,
                            std::string_view frame_id, const TactileImageOptions& options,
                            foxglove::RawImage* out, std::string* why) {
  out->Clear();
  if (frame.rows <= 0 || frame.cols <= 0) {
    return Fail(why, "tactile frame has " + std::to_string(frame.rows) + " x " +
                         std::to_string(frame.cols) + " taxels (both must be > 0)");
  }
  if (static_cast<std::int64_t>(frame.rows) * frame.cols > kMaxTaxels) {
    return Fail(why, "tactile frame of " + std::to_string(frame.rows) + " x " +
                         std::to_string(frame.cols) + " taxels exceeds its buffer of " +
                         std::to_string(kMaxTaxels));
  }
  const int k = options.upscale;
  if (k < 1 || k > kMaxTactileUpscale) {
    return Fail(why, "tactile upscale " + std::to_string(k) + " is outside 1 .. " +
                         std::to_string(kMaxTactileUpscale));
  }
  const bool color = options.mode == TactileImageMode::kColorMap;
  if (color && !(std::isfinite(options.full_scale) && options.full_scale > 0)) {
    return Fail(why, "colour map full_scale " + std::to_string(options.full_scale) +
                         " must be finite and > 0");
  }
  const int width = frame.cols * k;
  const int height = frame.rows * k;
  const int bytes_per_pixel = color ? 3 : 4;
  std::string bytes;
  bytes.reserve(static_cast<std::size_t>(width) * height * bytes_per_pixel);
  for (int row = 0; row < frame.rows; ++row) {
    std::string line;  // one image row of this taxel row
    line.reserve(static_cast<std::size_t>(width) * bytes_per_pixel);
    for (int col = 0; col < frame.cols; ++col) {
      const float value = frame.at(row, col);
      for (int i = 0; i < k; ++i) {
        if (color) {
          for (const std::uint8_t c : ColorMapRgb(value / options.full_scale)) {
            line.push_back(static_cast<char>(c));
          }
        } else {
          AppendFloatLittleEndian(value, line);
        }
      }
    }
    for (int i = 0; i < k; ++i) bytes += line;
  }
  SetTimestamp(stamp_unix_ns, out->mutable_timestamp());
  out->set_frame_id(std::string(frame_id));
  out->set_width(static_cast<std::uint32_t>(width));
  out->set_height(static_cast<std::uint32_t>(height));
  out->set_encoding(color ? "rgb8" : "32FC1");
  out->set_step(static_cast<std::uint32_t>(width * bytes_per_pixel));
  out->set_data(std::move(bytes));
  return true;
}

bool GreyImageToRawImage(const GreyImage& image, std::int64_t stamp_unix_ns,
                         std::string_view frame_id, foxglove::RawImage* out, std::string* why) {
  out->Clear();
  if (!image.HasValidSize()) {
    return Fail(why, "grey image of " + std::to_string(image.width) + " x " +
                         std::to_string(image.height) +
                         " pixels is empty or exceeds its buffer of " +
                         std::to_string(GreyImage::kMaxPixels));
  }
  SetTimestamp(stamp_unix_ns, out->mutable_timestamp());
  out->set_frame_id(std::string(frame_id));
  out->set_width(static_cast<std::uint32_t>(image.width));
  out->set_height(static_cast<std::uint32_t>(image.height));
  out->set_encoding("mono8");
  out->set_step(static_cast<std::uint32_t>(image.width));
  out->set_data(reinterpret_cast<const char*>(image.pixels.data()),
                static_cast<std::size_t>(image.size()));
  return true;
}

bool CameraFrameToCompressedImage(const CameraFrame& frame, std::int64_t stamp_unix_ns,
                                  std::string_view frame_id, foxglove::CompressedImage* out,
                                  std::string* why, int jpeg_quality) {
  out->Clear();
  if (frame.image.empty() || frame.image.width() <= 0 || frame.image.height() <= 0) {
    return Fail(why, "camera frame has no image");
  }
  if (frame.image.channels() != 1 && frame.image.channels() != 3) {
    return Fail(why, "camera image has " + std::to_string(frame.image.channels()) +
                         " channels (JPEG needs 1 or 3)");
  }
  if (jpeg_quality < 0 || jpeg_quality > 100) {
    return Fail(why, "JPEG quality " + std::to_string(jpeg_quality) + " is outside 0 .. 100");
  }
  std::vector<std::uint8_t> jpeg;
  const std::vector<int> params = {cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
  bool encoded = false;
  try {
    encoded = cv::imencode(".jpg", frame.image.View(), jpeg, params);
  } catch (const cv::Exception& e) {
    return Fail(why, std::string("JPEG encoding failed: ") + e.what());
  }
  if (!encoded) return Fail(why, "JPEG encoding failed");
  SetTimestamp(stamp_unix_ns, out->mutable_timestamp());
  out->set_frame_id(std::string(frame_id));
  out->set_format("jpeg");
  out->set_data(reinterpret_cast<const char*>(jpeg.data()), jpeg.size());
  return true;
}

bool ToFrameTransform(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation_m,
                      std::int64_t stamp_unix_ns, std::string_view parent, std::string_view child,
                      foxglove::FrameTransform* out, std::string* why) {
  out->Clear();
  if (parent.empty() || child.empty()) {
    return Fail(why, "transform needs parent and child frame names (got \"" + std::string(parent) +
                         "\" -> \"" + std::string(child) + "\")");
  }
  if (!AllFinite(rotation, translation_m)) {
    return Fail(why, "transform " + std::string(parent) + " -> " + std::string(child) +
                         " has a non-finite number");
  }
  if (!(rotation.norm() > 1e-12)) {
    return Fail(why, "transform " + std::string(parent) + " -> " + std::string(child) +
                         " has a zero quaternion");
  }
  const Eigen::Quaterniond q = rotation.normalized();
  SetTimestamp(stamp_unix_ns, out->mutable_timestamp());
  out->set_parent_frame_id(std::string(parent));
  out->set_child_frame_id(std::string(child));
  out->mutable_translation()->set_x(translation_m.x());
  out->mutable_translation()->set_y(translation_m.y());
  out->mutable_translation()->set_z(translation_m.z());
  out->mutable_rotation()->set_x(q.x());
  out->mutable_rotation()->set_y(q.y());
  out->mutable_rotation()->set_z(q.z());
  out->mutable_rotation()->set_w(q.w());
  return true;
}

bool MarkerPoseToFrameTransforms(const MarkerPose& pose, std::int64_t stamp_unix_ns,
                                 std::string_view camera_frame, foxglove::FrameTransforms* out,
                                 std::string* why) {
  out->Clear();
  if (camera_frame.empty()) return Fail(why, "marker pose needs a camera frame name");
  if (pose.object.empty()) return Fail(why, "marker pose has no object name");
  if (pose.marker_count < 0 || pose.marker_count > MarkerPose::kMaxMarkers) {
    return Fail(why, "marker pose has marker_count " + std::to_string(pose.marker_count) +
                         " outside 0 .. " + std::to_string(MarkerPose::kMaxMarkers));
  }
  const std::string_view object = pose.object.view();
  bool ok = true;
  if (pose.valid) ok = AddTransform(pose.X_CO, stamp_unix_ns, camera_frame, object, out, why);
  for (int i = 0; ok && i < pose.marker_count; ++i) {
    const MarkerObservation& marker = pose.markers[static_cast<std::size_t>(i)];
    ok = AddTransform(marker.X_CM, stamp_unix_ns, camera_frame,
                      "marker_" + std::to_string(marker.id), out, why);
  }
  if (ok && pose.valid && pose.has_world) {
    ok = AddTransform(pose.X_WO, stamp_unix_ns, "world", object, out, why);
  }
  if (!ok) out->Clear();
  return ok;
}

bool SensorPoseToFrameTransforms(const SensorPose& pose, std::int64_t stamp_unix_ns,
                                 foxglove::FrameTransforms* out, std::string* why) {
  out->Clear();
  if (!pose.valid) {
    return Fail(why, "sensor pose of " + pose.frame.str() + " is not valid (no kinematics)");
  }
  if (!AddTransform(pose.X_WS, stamp_unix_ns, pose.base.view(), pose.frame.view(), out, why)) {
    out->Clear();
    return false;
  }
  return true;
}

bool FramePoseToFrameTransforms(const FramePose& pose, std::int64_t stamp_unix_ns,
                                foxglove::FrameTransforms* out, std::string* why) {
  out->Clear();
  foxglove::FrameTransform transform;
  if (!ToFrameTransform(pose.rotation, pose.translation_m, stamp_unix_ns, pose.base.view(),
                        pose.body.view(), &transform, why)) {
    return false;
  }
  *out->add_transforms() = std::move(transform);
  return true;
}

}  // namespace vtp::view
