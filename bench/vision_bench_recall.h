#pragma once
/// @file
/// vision_bench (recall part): the realistic test set (tests/testing/marker_conditions.h)
/// per condition and method at one image size: recall, wrong detections, median IPPE
/// translation error, and met / not met against the goal (the default path's recall at
/// least 95 % of libapriltag decimate 1's); the tutorial photos; tag-free clutter.

namespace vtp {

/// Prints the per-condition table at width x height (focal length f_px, `frames` per
/// condition); returns true when every condition meets the recall goal.
bool PrintRecallTable(int width, int height, double f_px, int frames);
/// The tutorial photos; true when the goal is met on each (or the data is absent).
bool PrintPhotoRecall(const char* dir);
/// `frames` frames of clutter through the default path; true when nothing is found.
bool PrintClutterFalseDetections(int width, int height, int frames);

}  // namespace vtp
