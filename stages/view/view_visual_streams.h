#pragma once
/// @file
/// The View streams of the types a person looks at (the table in view_streams.h):
/// each offers Foxglove-schema channels (stages/view/foxglove_convert.h) beside the
/// project's protobuf message.

#include <memory>
#include <string>
#include <string_view>

#include "pipeline/stage.h"
#include "stages/view/view_streams.h"

namespace vtp::view_internal {

/// TactileFrame, ContactSet, MarkerPose, TrackedPatches, SensorPose, FramePose,
/// CameraFrame, GreyImage.
bool IsVisualType(std::string_view type);
/// The visual types that have no wire type: "CameraFrame, GreyImage".
std::string VisualOnlyTypeNames();
std::unique_ptr<ViewStream> MakeVisualStream(Stage& owner, const std::string& stream,
                                             const std::string& type, const std::string& topic,
                                             const ViewParams& params);

}  // namespace vtp::view_internal
