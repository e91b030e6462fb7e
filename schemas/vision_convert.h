#pragma once
/// @file
/// The vision payloads (stages/vision/vision_types.h) to and from their protobuf messages
/// (schemas/vtp/vision.proto), and Pose3 to and from vtp.v1.Pose. Same contract as
/// tactile_convert.h: ToProto sets everything but `header`; FromProto checks first and
/// returns false with the reason, leaving `out` untouched, on a message the fixed
/// arrays cannot hold.

#include <string>
#include <string_view>

#include "stages/vision/vision_types.h"
#include "vtp/vision.pb.h"

namespace vtp {

/// A pose's rotation must be finite with norm within 1e-3 of 1 (it is renormalized
/// when off by more than 1e-12, kept bit for bit otherwise); an unset rotation is the
/// identity. Translation finite.
void ToProto(const Pose3& in, v1::Pose* out);
bool FromProto(const v1::Pose& in, Pose3* out, std::string* why = nullptr,
               std::string_view where = "Pose");

/// At most kMaxMarkers markers, each with exactly 4 finite corners; object at most 31
/// bytes; every number finite.
void ToProto(const MarkerPose& in, v1::MarkerPose* out);
bool FromProto(const v1::MarkerPose& in, MarkerPose* out, std::string* why = nullptr);

/// At most kMaxPatches patches; names at most 31 bytes; a known warp with exactly its
/// number of parameters (2, 4, 6, 8); every number finite; iterations >= 0.
void ToProto(const TrackedPatches& in, v1::TrackedPatches* out);
bool FromProto(const v1::TrackedPatches& in, TrackedPatches* out, std::string* why = nullptr);

/// Number of warp parameters of `warp` (2, 4, 6 or 8).
int WarpParameterCount(WarpKind warp);

}  // namespace vtp
