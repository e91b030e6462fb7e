#pragma once
/// @file
/// The control-side payloads (stages/fusion/fusion_types.h) to and from their protobuf
/// messages (schemas/vtp/fusion.proto). Same contract as tactile_convert.h: ToProto
/// sets everything but `header`; FromProto checks first and returns false with the
/// reason, leaving `out` untouched, on a message the fixed arrays cannot hold.

#include <string>

#include "stages/fusion/fusion_types.h"
#include "vtp/fusion.pb.h"

namespace vtp {

/// Frame names at most 31 bytes; velocities finite.
void ToProto(const Twist& in, v1::Twist* out);
bool FromProto(const v1::Twist& in, Twist* out, std::string* why = nullptr);

/// A known phase; both projector diagonals exactly 6 finite entries; norms finite.
void ToProto(const FusionState& in, v1::FusionState* out);
bool FromProto(const v1::FusionState& in, FusionState* out, std::string* why = nullptr);

/// points_m a multiple of 3 and at most 3 * kMaxPoints values, all finite; frame at most
/// 31 bytes; a known primitive; primitive_parameters 7 finite values (or none: all 0).
void ToProto(const PointCloud& in, v1::PointCloud* out);
bool FromProto(const v1::PointCloud& in, PointCloud* out, std::string* why = nullptr);

}  // namespace vtp
