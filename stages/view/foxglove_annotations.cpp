// Image annotations (foxglove_convert.h): contacts, markers, tracked patches.
#include "stages/view/foxglove_convert.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <utility>

#include "stages/ssd/ssd_warp.h"

namespace vtp::view {
namespace {

struct Rgba {
  double r, g, b, a;
};
constexpr Rgba kWhite{1, 1, 1, 1};
constexpr Rgba kGreen{0.1, 0.9, 0.2, 1};
constexpr Rgba kOrange{1.0, 0.6, 0.1, 1};
constexpr Rgba kRed{1.0, 0.2, 0.2, 1};
constexpr Rgba kContact{1.0, 0.3, 0.3, 1};
constexpr Rgba kTranslucentBlack{0, 0, 0, 0.5};
constexpr Rgba kNone{0, 0, 0, 0};
constexpr double kLineThicknessPx = 2;
constexpr double kFontSizePx = 12;

bool Fail(std::string* why, std::string reason) {
  if (why != nullptr) *why = std::move(reason);
  return false;
}

void SetColor(const Rgba& c, foxglove::Color* out) {
  out->set_r(c.r);
  out->set_g(c.g);
  out->set_b(c.b);
  out->set_a(c.a);
}

void SetPoint(double x_px, double y_px, foxglove::Point2* out) {
  out->set_x(x_px);
  out->set_y(y_px);
}

void AddCircle(double x_px, double y_px, double diameter_px, const Rgba& outline,
               std::int64_t stamp_unix_ns, foxglove::ImageAnnotations* out) {
  foxglove::CircleAnnotation* circle = out->add_circles();
  SetTimestamp(stamp_unix_ns, circle->mutable_timestamp());
  SetPoint(x_px, y_px, circle->mutable_position());
  circle->set_diameter(diameter_px);
  circle->set_thickness(kLineThicknessPx);
  SetColor(kNone, circle->mutable_fill_color());
  SetColor(outline, circle->mutable_outline_color());
}

foxglove::PointsAnnotation* AddPoints(foxglove::PointsAnnotation::Type type, const Rgba& outline,
                                      std::int64_t stamp_unix_ns, foxglove::ImageAnnotations* out) {
  foxglove::PointsAnnotation* points = out->add_points();
  SetTimestamp(stamp_unix_ns, points->mutable_timestamp());
  points->set_type(type);
  SetColor(outline, points->mutable_outline_color());
  SetColor(kNone, points->mutable_fill_color());
  points->set_thickness(kLineThicknessPx);
  return points;
}

void AddText(double x_px, double y_px, std::string text, const Rgba& color,
             std::int64_t stamp_unix_ns, foxglove::ImageAnnotations* out) {
  foxglove::TextAnnotation* label = out->add_texts();
  SetTimestamp(stamp_unix_ns, label->mutable_timestamp());
  SetPoint(x_px, y_px, label->mutable_position());
  label->set_text(std::move(text));
  label->set_font_size(kFontSizePx);
  SetColor(color, label->mutable_text_color());
  SetColor(kTranslucentBlack, label->mutable_background_color());
}

std::string FormatForce(double force_n) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f N", force_n);
  return text;
}

bool ContactIsFinite(const ContactSet::Contact& c) {
  return std::isfinite(c.x_m) && std::isfinite(c.y_m) && std::isfinite(c.force_n) &&
         std::isfinite(c.orientation_rad) && std::isfinite(c.area_m2);
}

}  // namespace

double TaxelPositionToImagePx(double position_m, double pitch_m, int upscale) {
  return (position_m / pitch_m + kFoxglovePixelOffset) * upscale;
}

bool ContactSetToImageAnnotations(const ContactSet& contacts, std::int64_t stamp_unix_ns,
                                  const ContactAnnotationOptions& options,
                                  foxglove::ImageAnnotations* out, std::string* why) {
  out->Clear();
  if (contacts.count < 0 || contacts.count > ContactSet::kMaxContacts) {
    return Fail(why, "contact set has count " + std::to_string(contacts.count) + " outside 0 .. " +
                         std::to_string(ContactSet::kMaxContacts));
  }
  if (!(std::isfinite(options.pitch_m) && options.pitch_m > 0)) {
    return Fail(why,
                "taxel pitch " + std::to_string(options.pitch_m) + " m must be finite and > 0");
  }
  if (options.upscale < 1 || options.upscale > kMaxTactileUpscale) {
    return Fail(why, "tactile upscale " + std::to_string(options.upscale) + " is outside 1 .. " +
                         std::to_string(kMaxTactileUpscale));
  }
  if (!std::isfinite(options.line_taxels_per_n)) {
    return Fail(why, "line_taxels_per_n must be finite");
  }
  const double k = options.upscale;
  for (int i = 0; i < contacts.count; ++i) {
    const ContactSet::Contact& c = contacts.contacts[static_cast<std::size_t>(i)];
    if (!ContactIsFinite(c)) {
      out->Clear();
      return Fail(why, "contact " + std::to_string(c.id) + " has a non-finite number");
    }
    const double x_px = TaxelPositionToImagePx(c.x_m, options.pitch_m, options.upscale);
    const double y_px = TaxelPositionToImagePx(c.y_m, options.pitch_m, options.upscale);
    // A disc of the contact's area, at least one taxel across.
    const double disc_taxels =
        2 * std::sqrt(std::max(c.area_m2, 0.0) / std::numbers::pi) / options.pitch_m;
    AddCircle(x_px, y_px, std::max(disc_taxels, 1.0) * k, kContact, stamp_unix_ns, out);
    // Orientation line, centred on the centroid; +x along columns, +y along rows (down).
    const double half_px = 0.5 * options.line_taxels_per_n * std::abs(c.force_n) * k;
    const double dx = half_px * std::cos(c.orientation_rad);
    const double dy = half_px * std::sin(c.orientation_rad);
    foxglove::PointsAnnotation* line =
        AddPoints(foxglove::PointsAnnotation::LINE_LIST, kContact, stamp_unix_ns, out);
    SetPoint(x_px - dx, y_px - dy, line->add_points());
    SetPoint(x_px + dx, y_px + dy, line->add_points());
    AddText(x_px + 0.5 * k, y_px - 0.5 * k, std::to_string(c.id) + ": " + FormatForce(c.force_n),
            kWhite, stamp_unix_ns, out);
  }
  return true;
}

bool MarkerPoseToImageAnnotations(const MarkerPose& pose, std::int64_t stamp_unix_ns,
                                  foxglove::ImageAnnotations* out, std::string* why) {
  out->Clear();
  if (pose.marker_count < 0 || pose.marker_count > MarkerPose::kMaxMarkers) {
    return Fail(why, "marker pose has marker_count " + std::to_string(pose.marker_count) +
                         " outside 0 .. " + std::to_string(MarkerPose::kMaxMarkers));
  }
  const Rgba& color = pose.valid ? kGreen : kOrange;
  for (int i = 0; i < pose.marker_count; ++i) {
    const MarkerObservation& marker = pose.markers[static_cast<std::size_t>(i)];
    foxglove::PointsAnnotation* polygon =
        AddPoints(foxglove::PointsAnnotation::LINE_LOOP, color, stamp_unix_ns, out);
    for (const Eigen::Vector2f& corner : marker.corners_px) {
      if (!corner.allFinite()) {
        out->Clear();
        return Fail(why, "marker " + std::to_string(marker.id) + " has a non-finite corner");
      }
      SetPoint(corner.x() + kFoxglovePixelOffset, corner.y() + kFoxglovePixelOffset,
               polygon->add_points());
    }
    AddText(marker.corners_px[0].x() + kFoxglovePixelOffset,
            marker.corners_px[0].y() + kFoxglovePixelOffset, std::to_string(marker.id), color,
            stamp_unix_ns, out);
  }
  return true;
}

Eigen::Matrix3d PatchWarpMatrix(const TrackedPatches::Patch& patch) {
  return ssd::MatrixFromParameters(patch.warp, patch.parameters);
}

bool TrackedPatchesToImageAnnotations(const TrackedPatches& patches, std::int64_t stamp_unix_ns,
                                      std::span<const TemplateSizePx> template_sizes,
                                      foxglove::ImageAnnotations* out, std::string* why) {
  out->Clear();
  if (patches.count < 0 || patches.count > TrackedPatches::kMaxPatches) {
    return Fail(why, "tracked patches has count " + std::to_string(patches.count) +
                         " outside 0 .. " + std::to_string(TrackedPatches::kMaxPatches));
  }
  constexpr double kCircleDiameterPx = 8;
  for (int i = 0; i < patches.count; ++i) {
    const TrackedPatches::Patch& patch = patches.patches[static_cast<std::size_t>(i)];
    const std::string name = patch.name.str();
    if (!patch.center_px.allFinite()) {
      out->Clear();
      return Fail(why, "patch " + name + " has a non-finite centre");
    }
    const Rgba& color = patch.converged ? kGreen : kRed;
    const double x_px = patch.center_px.x() + kFoxglovePixelOffset;
    const double y_px = patch.center_px.y() + kFoxglovePixelOffset;
    AddCircle(x_px, y_px, kCircleDiameterPx, color, stamp_unix_ns, out);
    AddText(x_px + kCircleDiameterPx, y_px, name, color, stamp_unix_ns, out);
    if (static_cast<std::size_t>(i) >= template_sizes.size()) continue;
    const TemplateSizePx size = template_sizes[static_cast<std::size_t>(i)];
    if (size.width <= 0 || size.height <= 0) continue;
    const Eigen::Matrix3d H = PatchWarpMatrix(patch);
    if (!H.allFinite()) {
      out->Clear();
      return Fail(why, "patch " + name + " has a non-finite warp parameter");
    }
    const double w = size.width - 1.0;
    const double h = size.height - 1.0;
    foxglove::PointsAnnotation* outline =
        AddPoints(foxglove::PointsAnnotation::LINE_LOOP, color, stamp_unix_ns, out);
    for (const Eigen::Vector3d& corner : {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(w, 0, 1),
                                          Eigen::Vector3d(w, h, 1), Eigen::Vector3d(0, h, 1)}) {
      const Eigen::Vector3d image = H * corner;
      if (!(std::abs(image.z()) > 1e-12)) {
        out->Clear();
        return Fail(why, "patch " + name + "'s homography sends a template corner to infinity");
      }
      SetPoint(image.x() / image.z() + kFoxglovePixelOffset,
               image.y() / image.z() + kFoxglovePixelOffset, outline->add_points());
    }
  }
  return true;
}

}  // namespace vtp::view
