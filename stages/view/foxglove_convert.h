#pragma once
/// @file
/// vtpipe's in-process payloads to Foxglove's well-known messages (schemas/foxglove), for
/// the live view's standard panels: tactile frames and camera images to RawImage /
/// CompressedImage, contacts, markers and tracked patches to ImageAnnotations, poses to
/// FrameTransforms.
///
/// Every function stamps the message(s) with `stamp_unix_ns` (ns since the Unix epoch)
/// and writes into `out`, which it clears first. A function returning bool returns false
/// with the reason in `why` (when not null) on input it cannot convert; `out` is then
/// cleared.
///
/// Pixel coordinates. vtpipe's image payloads put the centre of the top-left pixel at
/// (0, 0) (OpenCV's convention); Foxglove's annotations put the top-left *corner* of the
/// top-left pixel at (0, 0). Annotations therefore carry vtpipe pixel coordinates plus
/// kFoxglovePixelOffset (0.5), so that they land on the right pixels in the panel.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "foxglove/CompressedImage.pb.h"
#include "foxglove/FrameTransforms.pb.h"
#include "foxglove/ImageAnnotations.pb.h"
#include "foxglove/RawImage.pb.h"
#include "stages/fusion/fusion_payloads.h"
#include "stages/fusion/sensor_pose.h"
#include "stages/tactile/optical_image.h"
#include "stages/tactile/tactile_frame.h"
#include "stages/vision/camera_frame.h"
#include "stages/vision/vision_types.h"

namespace vtp::view {

/// Added to a vtpipe pixel coordinate (pixel centre at 0) to get Foxglove's (corner at 0).
inline constexpr double kFoxglovePixelOffset = 0.5;
/// Largest tactile upscale factor accepted (32 × 32 taxels × 64 = 2048 px square).
inline constexpr int kMaxTactileUpscale = 64;
inline constexpr int kDefaultJpegQuality = 80;

/// Sets `out` to `stamp_unix_ns` (nanos in [0, 1e9), seconds rounded down, also when
/// negative).
void SetTimestamp(std::int64_t stamp_unix_ns, google::protobuf::Timestamp* out);

// ---- Images ----------------------------------------------------------------------------

enum class TactileImageMode {
  kFloat32,   ///< "32FC1": the values as they are, 4 bytes little-endian each
  kColorMap,  ///< "rgb8": the values through ColorMapRgb, scaled 0 … full_scale
};

struct TactileImageOptions {
  TactileImageMode mode = TactileImageMode::kColorMap;
  /// The value drawn in the top colour (kColorMap): Pa when the frame is calibrated,
  /// counts when raw. Values at or below 0 (and NaN) get the bottom colour.
  double full_scale = 1.0;
  /// Each taxel is drawn as upscale × upscale pixels (1 … kMaxTactileUpscale).
  int upscale = 1;
};

/// A perceptual colour map (viridis, interpolated linearly between 9 stops): fraction
/// 0 → dark purple (68, 1, 84), 1 → yellow (253, 231, 37); clamped to [0, 1], NaN → 0.
std::array<std::uint8_t, 3> ColorMapRgb(double fraction);

/// The tactile frame as an image of cols × upscale by rows × upscale pixels: row r of the
/// frame is image rows r·upscale … r·upscale + upscale − 1 (x along columns, y along rows,
/// as ContactSet positions). False when rows or cols ≤ 0, rows × cols > kMaxTaxels,
/// upscale outside 1 … kMaxTactileUpscale, or (kColorMap) full_scale not finite and > 0.
bool TactileFrameToRawImage(const TactileFrame& frame, std::int64_t stamp_unix_ns,
                            std::string_view frame_id, const TactileImageOptions& options,
                            foxglove::RawImage* out, std::string* why = nullptr);

/// "mono8", step = width. False unless image.HasValidSize().
bool GreyImageToRawImage(const GreyImage& image, std::int64_t stamp_unix_ns,
                         std::string_view frame_id, foxglove::RawImage* out,
                         std::string* why = nullptr);

/// JPEG ("jpeg") of a grey or BGR frame (cv::imencode). False on an empty image, a channel
/// count other than 1 or 3, jpeg_quality outside 0 … 100, or an encoder failure.
bool CameraFrameToCompressedImage(const CameraFrame& frame, std::int64_t stamp_unix_ns,
                                  std::string_view frame_id, foxglove::CompressedImage* out,
                                  std::string* why = nullptr,
                                  int jpeg_quality = kDefaultJpegQuality);

// ---- Annotations -----------------------------------------------------------------------

/// The pixel coordinate, in Foxglove's convention, of a position on a tactile array drawn
/// by TactileFrameToRawImage: (position_m / pitch_m + 0.5) · upscale. The centre of taxel
/// 0 is thus at upscale / 2 (in vtpipe's pixel-centre convention: (upscale − 1) / 2),
/// the centre of taxel i at (i + 0.5) · upscale.
double TaxelPositionToImagePx(double position_m, double pitch_m, int upscale);

struct ContactAnnotationOptions {
  double pitch_m = 0;  ///< the array's taxel pitch (TactileFrame::pitch_m), > 0
  int upscale = 1;     ///< the upscale of the image the annotations go on
  /// Length of the orientation line per newton of force, in taxels (× upscale pixels).
  double line_taxels_per_n = 2.0;
};

/// Per contact: a circle at its centroid (TaxelPositionToImagePx) whose diameter is that
/// of a disc of the contact's area (at least one taxel), a line through the centroid along
/// its orientation (LINE_LIST, length line_taxels_per_n · force_n taxels), and a text
/// "<id>: <force> N" beside it. False on count outside 0 … kMaxContacts, pitch_m not finite
/// and > 0, upscale outside 1 … kMaxTactileUpscale or a non-finite number in a contact.
bool ContactSetToImageAnnotations(const ContactSet& contacts, std::int64_t stamp_unix_ns,
                                  const ContactAnnotationOptions& options,
                                  foxglove::ImageAnnotations* out, std::string* why = nullptr);

/// Per marker: its four corners as a LINE_LOOP (OpenCV's corner order, + 0.5 px) and its
/// id as text at the first (top-left) corner. Green when the pose is valid, orange when
/// not. False on marker_count outside 0 … kMaxMarkers or a non-finite corner.
bool MarkerPoseToImageAnnotations(const MarkerPose& pose, std::int64_t stamp_unix_ns,
                                  foxglove::ImageAnnotations* out, std::string* why = nullptr);

/// A template's size in pixels, for the outline of a tracked patch.
struct TemplateSizePx {
  int width = 0;
  int height = 0;
};

/// Per patch: a circle at center_px and its name as text; when template_sizes has an entry
/// for the patch (template_sizes[i] for patch i, both sizes > 0), also the template's
/// outline through the warp: a LINE_LOOP of the images of its corner pixels (0, 0),
/// (w − 1, 0), (w − 1, h − 1), (0, h − 1). Green when converged, red otherwise. False on
/// count outside 0 … kMaxPatches, a non-finite centre or parameter, or a homography that
/// sends a corner to infinity.
bool TrackedPatchesToImageAnnotations(const TrackedPatches& patches, std::int64_t stamp_unix_ns,
                                      std::span<const TemplateSizePx> template_sizes,
                                      foxglove::ImageAnnotations* out, std::string* why = nullptr);

/// The 3 × 3 warp of a patch from template pixels (origin: its top-left pixel) to image
/// pixels, from the published parameters (ssd::MatrixFromParameters).
Eigen::Matrix3d PatchWarpMatrix(const TrackedPatches::Patch& patch);

// ---- Transforms ------------------------------------------------------------------------

/// One transform: `child` in `parent`, rotation x, y, z, w from the (normalized) quaternion.
/// False on empty names, a non-finite number or a zero quaternion.
bool ToFrameTransform(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation_m,
                      std::int64_t stamp_unix_ns, std::string_view parent, std::string_view child,
                      foxglove::FrameTransform* out, std::string* why = nullptr);

/// camera_frame → object (X_CO) when the pose is valid; camera_frame → "marker_<id>" (X_CM)
/// for each marker; "world" → object (X_WO) when valid and has_world. False on an empty
/// camera_frame or object name, marker_count outside 0 … kMaxMarkers, or a bad pose.
bool MarkerPoseToFrameTransforms(const MarkerPose& pose, std::int64_t stamp_unix_ns,
                                 std::string_view camera_frame, foxglove::FrameTransforms* out,
                                 std::string* why = nullptr);

/// base → frame (X_WS). False when the pose is not valid or a name is empty.
bool SensorPoseToFrameTransforms(const SensorPose& pose, std::int64_t stamp_unix_ns,
                                 foxglove::FrameTransforms* out, std::string* why = nullptr);

/// base → body (X_AB). False when a name is empty or a number is not finite.
bool FramePoseToFrameTransforms(const FramePose& pose, std::int64_t stamp_unix_ns,
                                foxglove::FrameTransforms* out, std::string* why = nullptr);

}  // namespace vtp::view
