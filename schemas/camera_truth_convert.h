#pragma once
/// @file
/// CameraSim's ground truth (stages/camera_sim/camera_truth.h) to and from vtp.v1.CameraTruth
/// (schemas/vtp/vision.proto). Same contract as vision_convert.h: ToProto sets everything
/// but `header`; FromProto checks first and returns false with the reason, leaving `out`
/// untouched; entries past the message's counts are reset to their defaults.

#include <string>

#include "stages/camera_sim/camera_truth.h"
#include "vtp/vision.pb.h"

namespace vtp {

/// At most kMaxMarkers markers and kMaxPatches patches; exactly 4 corners each, 9
/// homography and 6 affine entries per patch; patch names at most 31 bytes; poses as
/// vision_convert.h's Pose3; every number finite.
void ToProto(const CameraTruth& in, v1::CameraTruth* out);
bool FromProto(const v1::CameraTruth& in, CameraTruth* out, std::string* why = nullptr);

}  // namespace vtp
