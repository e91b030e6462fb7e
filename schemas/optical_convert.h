#pragma once
/// @file
/// The optical three-axis sensor's forces (stages/tactile/optical_three_axis.h) and the
/// optical simulator's truth (stages/sim/optical_sim.h) to and from their protobuf
/// messages (schemas/vtp/optical.proto). Same contract as tactile_convert.h: ToProto
/// sets everything but `header`; FromProto checks first and returns false with the
/// reason, leaving `out` untouched; entries past the message's count are reset.
///
/// Only the payload structs of those stage headers are used (no stage code), so the
/// schemas library needs no link to vtp::tactile or vtp::sim.

#include <string>

#include "stages/sim/optical_sim.h"
#include "stages/tactile/optical_three_axis.h"
#include "vtp/optical.pb.h"

namespace vtp {

/// At most kMaxOpticalElements elements; flags only the five TactileFlag bits; a known
/// stiffness; max_force_element −1 or an element index; contact_pixels >= 0; every
/// number finite.
void ToProto(const OpticalForces& in, v1::OpticalForces* out);
bool FromProto(const v1::OpticalForces& in, OpticalForces* out, std::string* why = nullptr);

/// A known phase; at most kMaxOpticalElements elements; max_force_element −1 or an
/// element index; radius_px >= 0; every number finite.
void ToProto(const OpticalTruth& in, v1::OpticalTruth* out);
bool FromProto(const v1::OpticalTruth& in, OpticalTruth* out, std::string* why = nullptr);

}  // namespace vtp
