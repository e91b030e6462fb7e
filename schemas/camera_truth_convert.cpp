#include "schemas/camera_truth_convert.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "schemas/convert_checks.h"
#include "schemas/vector_convert.h"
#include "schemas/vision_convert.h"

namespace vtp {

using convert::CheckCount;
using convert::CheckFinite;
using convert::CheckName;
using convert::EntryField;
using convert::Reject;
using convert::SetVector;
using convert::ToEigen;

namespace {

using Corners = std::array<Eigen::Vector2d, 4>;
using Vector2s = google::protobuf::RepeatedPtrField<v1::Vector2>;

void SetCorners(const Corners& in, Vector2s* out) {
  out->Clear();
  for (const Eigen::Vector2d& c : in) SetVector(c, out->Add());
}

bool ReadCorners(const Vector2s& in, std::string_view where, Corners* out, std::string* why) {
  if (in.size() != 4) {
    return Reject(why, where, std::to_string(in.size()) + " corners, must have 4");
  }
  for (int k = 0; k < 4; ++k) {
    (*out)[static_cast<std::size_t>(k)] = ToEigen(in.Get(k));
    if (!(*out)[static_cast<std::size_t>(k)].allFinite()) return Reject(why, where, "not finite");
  }
  return true;
}

// A patch's frame-0 mappings may be NaN: undefined when its first view is degenerate
// (a patch attached to the camera is seen edge-on through the plane homography), as
// CameraSim writes them; an infinity is still rejected.
template <int R, int C>
bool ReadMatrix(const google::protobuf::RepeatedField<double>& in, std::string_view where,
                Eigen::Matrix<double, R, C>* out, std::string* why) {
  if (in.size() != R * C) {
    return Reject(why, where,
                  std::to_string(in.size()) + " entries, must have " + std::to_string(R * C));
  }
  for (double v : in) {
    if (std::isinf(v)) return Reject(why, where, "infinite entry");
  }
  for (int r = 0; r < R; ++r) {
    for (int c = 0; c < C; ++c) (*out)(r, c) = in.Get(r * C + c);
  }
  return true;
}

template <int R, int C>
void SetMatrix(const Eigen::Matrix<double, R, C>& in,
               google::protobuf::RepeatedField<double>* out) {
  out->Resize(R * C, 0.0);
  for (int r = 0; r < R; ++r) {
    for (int c = 0; c < C; ++c) out->Set(r * C + c, in(r, c));
  }
}

// An unused entry: CameraTruth's defaults, with the Eigen members (which a default
// constructor leaves uninitialized) zeroed.
CameraTruth::Marker EmptyMarker() {
  CameraTruth::Marker m;
  m.corners_px.fill(Eigen::Vector2d::Zero());
  return m;
}

CameraTruth::Patch EmptyPatch() {
  CameraTruth::Patch p;
  p.center_px.setZero();
  p.corners_px.fill(Eigen::Vector2d::Zero());
  return p;
}

void ToProto(const CameraTruth::Marker& in, v1::CameraTruth::Marker* out) {
  out->set_id(in.id);
  out->set_size_m(in.size_m);
  ToProto(in.X_CM, out->mutable_x_cm());
  SetCorners(in.corners_px, out->mutable_corners_px());
  out->set_visible(in.visible);
}

bool FromProto(const v1::CameraTruth::Marker& in, int i, CameraTruth::Marker* out,
               std::string* why) {
  constexpr std::string_view kList = "CameraTruth.markers";
  CameraTruth::Marker m;
  if (!CheckFinite(in.size_m(), EntryField(kList, i, "size_m"), why) ||
      !FromProto(in.x_cm(), &m.X_CM, why, EntryField(kList, i, "x_cm")) ||
      !ReadCorners(in.corners_px(), EntryField(kList, i, "corners_px"), &m.corners_px, why)) {
    return false;
  }
  m.id = in.id();
  m.size_m = in.size_m();
  m.visible = in.visible();
  *out = m;
  return true;
}

void ToProto(const CameraTruth::Patch& in, v1::CameraTruth::Patch* out) {
  out->set_name(in.name.c_str(), in.name.size());
  out->set_size_m(in.size_m);
  ToProto(in.X_CP, out->mutable_x_cp());
  SetVector(in.center_px, out->mutable_center_px());
  SetCorners(in.corners_px, out->mutable_corners_px());
  SetMatrix(in.H_from_first, out->mutable_h_from_first());
  SetMatrix(in.affine_from_first, out->mutable_affine_from_first());
  out->set_visible(in.visible);
}

bool FromProto(const v1::CameraTruth::Patch& in, int i, CameraTruth::Patch* out, std::string* why) {
  constexpr std::string_view kList = "CameraTruth.patches";
  CameraTruth::Patch p;
  p.center_px = ToEigen(in.center_px());
  if (!CheckName(in.name(), FixedString<32>::kCapacity, EntryField(kList, i, "name"), why) ||
      !CheckFinite(in.size_m(), EntryField(kList, i, "size_m"), why) ||
      !FromProto(in.x_cp(), &p.X_CP, why, EntryField(kList, i, "x_cp")) ||
      !ReadCorners(in.corners_px(), EntryField(kList, i, "corners_px"), &p.corners_px, why) ||
      !ReadMatrix(in.h_from_first(), EntryField(kList, i, "h_from_first"), &p.H_from_first, why) ||
      !ReadMatrix(in.affine_from_first(), EntryField(kList, i, "affine_from_first"),
                  &p.affine_from_first, why)) {
    return false;
  }
  if (!p.center_px.allFinite()) {
    return Reject(why, EntryField(kList, i, "center_px"), "not finite");
  }
  p.name.assign(in.name());
  p.size_m = in.size_m();
  p.visible = in.visible();
  *out = p;
  return true;
}

}  // namespace

void ToProto(const CameraTruth& in, v1::CameraTruth* out) {
  out->set_camera_id(in.camera_id);
  out->set_index(in.index);
  out->set_time_s(in.time_s);
  ToProto(in.X_WC, out->mutable_x_wc());
  ToProto(in.X_CO, out->mutable_x_co());
  auto* markers = out->mutable_markers();
  markers->Clear();
  const int n_markers = std::clamp(in.marker_count, 0, CameraTruth::kMaxMarkers);
  for (int i = 0; i < n_markers; ++i) {
    ToProto(in.markers[static_cast<std::size_t>(i)], markers->Add());
  }
  auto* patches = out->mutable_patches();
  patches->Clear();
  const int n_patches = std::clamp(in.patch_count, 0, CameraTruth::kMaxPatches);
  for (int i = 0; i < n_patches; ++i) {
    ToProto(in.patches[static_cast<std::size_t>(i)], patches->Add());
  }
}

bool FromProto(const v1::CameraTruth& in, CameraTruth* out, std::string* why) {
  if (!CheckCount(in.markers_size(), CameraTruth::kMaxMarkers, "CameraTruth.markers", why) ||
      !CheckCount(in.patches_size(), CameraTruth::kMaxPatches, "CameraTruth.patches", why) ||
      !CheckFinite(in.time_s(), "CameraTruth.time_s", why)) {
    return false;
  }
  // Checked into a scratch copy first, so `out` is untouched on failure.
  static thread_local CameraTruth scratch;
  if (!FromProto(in.x_wc(), &scratch.X_WC, why, "CameraTruth.x_wc") ||
      !FromProto(in.x_co(), &scratch.X_CO, why, "CameraTruth.x_co")) {
    return false;
  }
  for (int i = 0; i < CameraTruth::kMaxMarkers; ++i) {
    CameraTruth::Marker& m = scratch.markers[static_cast<std::size_t>(i)];
    if (i >= in.markers_size()) {
      m = EmptyMarker();
    } else if (!FromProto(in.markers(i), i, &m, why)) {
      return false;
    }
  }
  for (int i = 0; i < CameraTruth::kMaxPatches; ++i) {
    CameraTruth::Patch& p = scratch.patches[static_cast<std::size_t>(i)];
    if (i >= in.patches_size()) {
      p = EmptyPatch();
    } else if (!FromProto(in.patches(i), i, &p, why)) {
      return false;
    }
  }
  scratch.camera_id = in.camera_id();
  scratch.index = in.index();
  scratch.time_s = in.time_s();
  scratch.marker_count = in.markers_size();
  scratch.patch_count = in.patches_size();
  *out = scratch;
  return true;
}

}  // namespace vtp
