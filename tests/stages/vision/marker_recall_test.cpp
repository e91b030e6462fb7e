// Recall of the default marker path against libapriltag (decimate 1) on the realistic test
// set (tests/testing/marker_conditions.h): every rendered condition, the tutorial photos,
// and no detection at all in tag-free clutter. Prints the per-condition table.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "stages/marker/marker_pose.h"
#include "tests/testing/marker_conditions.h"

namespace vtp {
namespace {

using testing::MarkerMethod;

const char kPhotos[] = "../shared/data/aruco-tutorial";
constexpr int kFrames = 10;

void PrintRow(const std::string& set, MarkerMethod method, const testing::MethodScore& s) {
  std::printf("%-34s %-24s %4d/%-4d %6.1f%% wrong %3d  t_err %7.3f mm\n", set.c_str(),
              testing::MethodName(method), s.found, s.markers, 100 * s.recall(), s.wrong,
              s.median_translation_error_m * 1e3);
}

TEST(MarkerRecall, RenderedTruthIsExactForLibapriltagOnACleanFrame) {
  // Validates the truth: on clean frames libapriltag d1's corners lie within 0.5 px.
  const testing::MarkerTestSet set = testing::RenderCondition("clean", 640, 480, 600, 4);
  ASSERT_EQ(set.frames.size(), 4u);
  MarkerDetectorOptions options;
  options.backend = MarkerBackend::kAprilTag;
  options.apriltag_quad_decimate = 1;
  options.refinement.method = CornerRefinement::kNone;
  MarkerDetector detector(options);
  for (const testing::LabelledFrame& frame : set.frames) {
    ASSERT_EQ(frame.markers.size(), 1u);
    std::vector<DetectedMarker> found;
    detector.Detect(frame.gray, cv::Rect(), found);
    ASSERT_EQ(found.size(), 1u);
    EXPECT_EQ(found[0].id, frame.markers[0].id);
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_LT(cv::norm(found[0].corners[k] - frame.markers[0].corners[k]), 0.5) << k;
    }
  }
}

TEST(MarkerRecall, DefaultPathFindsWhatLibapriltagFindsOnEveryRenderedCondition) {
  for (const std::string& name : testing::RenderedConditionNames()) {
    SCOPED_TRACE(name);
    const testing::MarkerTestSet set = testing::RenderCondition(name, 640, 480, 600, kFrames);
    const testing::MethodScore reference = testing::Score(set, MarkerMethod::kAprilTagD1);
    const testing::MethodScore vtp = testing::Score(set, MarkerMethod::kVtpDefault);
    PrintRow(name, MarkerMethod::kAprilTagD1, reference);
    PrintRow(name, MarkerMethod::kVtpDefault, vtp);
    ASSERT_GT(reference.markers, 0);
    EXPECT_GE(vtp.recall(), 0.95 * reference.recall());
    EXPECT_EQ(vtp.wrong, 0);
    // Pose error per condition is reported (vision_bench), not asserted: next to a dark
    // finger the edge refinement is biased (finger_beside: 1.8x libapriltag's).
  }
}

TEST(MarkerRecall, DefaultPathFindsTheGoldOfTheTutorialPhotos) {
  if (!std::filesystem::exists(kPhotos)) GTEST_SKIP() << kPhotos << " is absent";
  const std::vector<testing::MarkerTestSet> photos = testing::PhotoSets(kPhotos);
  ASSERT_EQ(photos.size(), 4u);
  for (const testing::MarkerTestSet& set : photos) {
    SCOPED_TRACE(set.name);
    const testing::MethodScore reference = testing::Score(set, MarkerMethod::kAprilTagD1);
    const testing::MethodScore vtp = testing::Score(set, MarkerMethod::kVtpDefault);
    PrintRow(set.name, MarkerMethod::kAprilTagD1, reference);
    PrintRow(set.name, MarkerMethod::kVtpDefault, vtp);
    EXPECT_GE(vtp.recall(), 0.95 * reference.recall());
    EXPECT_EQ(vtp.wrong, 0);
  }
}

TEST(MarkerRecall, NoDetectionInAThousandFramesOfClutter) {
  MarkerPoseParams params;
  // Every frame through libapriltag too: by default it backs off while it finds nothing.
  params.apriltag_backoff_searches = 1;
  MarkerDetector detector(DetectorOptionsFor(params));
  MarkerTracker tracker(detector, TrackerOptionsFor(params));
  std::vector<DetectedMarker> found;
  int detections = 0;
  for (int i = 0; i < 1000; ++i) {
    tracker.Detect(testing::ClutterFrame(320, 240, i), found);
    detections += static_cast<int>(found.size());
  }
  EXPECT_EQ(detections, 0);
  // Every clutter frame misses its marker: aruco, libapriltag at decimate 2, then at 1.
  EXPECT_EQ(detector.apriltag_acquisitions(), 1000u);
  EXPECT_EQ(detector.full_resolution_retries(), 1000u);
}

}  // namespace
}  // namespace vtp
