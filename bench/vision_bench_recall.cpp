#include "bench/vision_bench_recall.h"

#include <cstdio>
#include <string>
#include <vector>

#include "stages/marker/marker_pose.h"
#include "tests/testing/marker_conditions.h"

namespace vtp {

namespace {

using testing::MarkerMethod;
using testing::MethodScore;

constexpr double kRecallGoal = 0.95;  // of libapriltag decimate 1's

void PrintHeader(const char* what) {
  std::printf("\n%s\n%-30s", what, "condition");
  for (MarkerMethod m : testing::kAllMethods) std::printf(" %30s", testing::MethodName(m));
  std::printf("  goal\n");
}

/// One row: recall (found/markers), wrong, t_err per method; returns the goal's verdict.
bool PrintRow(const testing::MarkerTestSet& set) {
  std::vector<MethodScore> scores;
  for (MarkerMethod m : testing::kAllMethods) scores.push_back(testing::Score(set, m));
  const MethodScore& reference = scores[0];  // libapriltag d1
  const MethodScore& vtp = scores.back();    // vtp default
  const bool met = vtp.recall() >= kRecallGoal * reference.recall() && vtp.wrong == 0;
  std::printf("%-30s", set.name.c_str());
  for (const MethodScore& s : scores) {
    char cell[96];
    if (s.median_translation_error_m > 0) {
      std::snprintf(cell, sizeof cell, "%3.0f%% %dw %5.2fmm %5.2fms", 100 * s.recall(), s.wrong,
                    s.median_translation_error_m * 1e3, s.cpu_ms_per_frame);
    } else {
      std::snprintf(cell, sizeof cell, "%3.0f%% (%d/%d) %dw %5.2fms", 100 * s.recall(), s.found,
                    s.markers, s.wrong, s.cpu_ms_per_frame);
    }
    std::printf(" %30s", cell);
  }
  std::printf("  %s\n", met ? "met" : "NOT MET");
  return met;
}

}  // namespace

bool PrintRecallTable(int width, int height, double f_px, int frames) {
  char title[600];
  std::snprintf(title, sizeof title,
                "Recall at %dx%d (f %.0f px), %d frames per condition: found = id and 4 corners "
                "within 3 px of the truth; w = wrong detections; mm = median IPPE translation "
                "error of the found; ms = detection CPU ms/frame. Goal: vtp default >= 95%% of "
                "libapriltag d1, no wrong",
                width, height, f_px, frames);
  PrintHeader(title);
  bool all = true;
  for (const std::string& name : testing::RenderedConditionNames()) {
    all = PrintRow(testing::RenderCondition(name, width, height, f_px, frames)) && all;
  }
  return all;
}

bool PrintPhotoRecall(const char* dir) {
  const std::vector<testing::MarkerTestSet> sets = testing::PhotoSets(dir);
  if (sets.empty()) {
    std::printf("\n(no %s: photographs skipped)\n", dir);
    return true;
  }
  PrintHeader(
      "Recall on OpenCV's tutorial photographs (gold corners of OpenCV's test; libapriltag "
      "reads their ArUco dictionaries through a family made from them)");
  bool all = true;
  for (const testing::MarkerTestSet& set : sets) all = PrintRow(set) && all;
  return all;
}

bool PrintClutterFalseDetections(int width, int height, int frames) {
  MarkerPoseParams params;
  MarkerDetector detector(DetectorOptionsFor(params));
  MarkerTracker tracker(detector, TrackerOptionsFor(params));
  std::vector<DetectedMarker> found;
  int detections = 0;
  for (int i = 0; i < frames; ++i) {
    tracker.Detect(testing::ClutterFrame(width, height, i), found);
    detections += static_cast<int>(found.size());
  }
  std::printf("\nTag-free clutter, %d frames at %dx%d through vtp default: %d detections  %s\n",
              frames, width, height, detections, detections == 0 ? "met" : "NOT MET");
  return detections == 0;
}

}  // namespace vtp
