// VideoSource: image folders and globs, a video written here, end of stream, bad inputs.
#include "stages/vision/video_source.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/aruco.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "tests/testing/expect_config_error.h"
#include "tests/testing/stage_harness.h"
#include "tests/testing/temp_path.h"

namespace vtp {
namespace {

const std::string kTutorial = "../shared/data/aruco-tutorial";

/// Runs the source until it finishes (at most `limit` calls); returns its frames.
std::vector<Message<CameraFrame>> RunToEnd(VideoSource& source, int limit = 100) {
  testing::StageHarness h(source, 256);
  h.Watch<CameraFrame>("frames");
  for (int i = 0; i < limit && !source.end_of_stream(); ++i) {
    h.SetTimeNs(i * 1'000'000);
    h.Process();
  }
  return h.Drain<CameraFrame>("frames");
}

std::string ConfigErrorOf(VideoSource& source) {
  try {
    source.Start();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(VideoSource, ReadsTheTutorialPhotosInNameOrderThenFinishes) {
  if (!std::filesystem::is_directory(kTutorial)) GTEST_SKIP() << kTutorial << " is absent";
  VideoSourceParams p;
  p.path = kTutorial;
  p.rate_hz = 10;
  p.camera_file = kTutorial + "/tutorial_camera_params.yml";
  VideoSource source(p);
  const std::vector<Message<CameraFrame>> frames = RunToEnd(source);
  const std::vector<std::string> files = ListImageSequence(kTutorial);
  ASSERT_EQ(files.size(), 5u);
  ASSERT_EQ(frames.size(), files.size());
  EXPECT_TRUE(source.end_of_stream());
  for (std::size_t i = 0; i < files.size(); ++i) {
    const CameraFrame& f = frames[i].payload;
    EXPECT_EQ(f.index, static_cast<std::int64_t>(i));
    EXPECT_EQ(f.capture_ns, static_cast<std::int64_t>(i) * 100'000'000);  // index / rate
    EXPECT_DOUBLE_EQ(f.intrinsics.fx, 628.158);
    EXPECT_EQ(f.intrinsics.width, 640);
    // The pooled copy holds exactly the decoded photo.
    const cv::Mat expected = cv::imread(files[i], cv::IMREAD_COLOR);
    EXPECT_EQ(cv::norm(f.image.View(), expected, cv::NORM_INF), 0) << files[i];
  }
  // The frame of singlemarkersoriginal.jpg shows OpenCV's six tutorial markers.
  const auto it = std::find_if(files.begin(), files.end(), [](const std::string& f) {
    return f.ends_with("singlemarkersoriginal.jpg");
  });
  ASSERT_NE(it, files.end());
  std::vector<int> ids;
  std::vector<std::vector<cv::Point2f>> corners;
  cv::aruco::detectMarkers(
      frames[static_cast<std::size_t>(it - files.begin())].payload.image.View(),
      cv::aruco::getPredefinedDictionary(cv::aruco::DICT_6X6_250), corners, ids);
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<int>{23, 40, 62, 98, 124, 203}));
  EXPECT_EQ(source.pool().stats().high_water, 5);  // the harness holds every frame
}

TEST(VideoSource, GlobSelectsAndSortsAndGreyConverts) {
  if (!std::filesystem::is_directory(kTutorial)) GTEST_SKIP() << kTutorial << " is absent";
  VideoSourceParams p;
  p.path = kTutorial + "/*.png";
  p.grey = true;
  VideoSource source(p);
  const auto frames = RunToEnd(source);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].payload.image.channels(), 1);
  const cv::Mat expected = cv::imread(kTutorial + "/diamondmarkers.png", cv::IMREAD_GRAYSCALE);
  EXPECT_EQ(cv::norm(frames[0].payload.image.View(), expected, cv::NORM_INF), 0);
  EXPECT_FALSE(frames[0].payload.intrinsics.valid());  // no camera_file
  EXPECT_EQ(frames[0].payload.intrinsics.name.view(), "video");
}

TEST(VideoSource, VideoFileWithContainerTimestampsEndsCleanly) {
  const std::string path = testing::TempPath("clip.avi");
  constexpr int kFrames = 12;
  {
    cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10,
                           cv::Size(160, 120));
    ASSERT_TRUE(writer.isOpened()) << "cv::VideoWriter cannot write MJPG .avi here";
    for (int i = 0; i < kFrames; ++i) {
      cv::Mat frame(120, 160, CV_8UC3, cv::Scalar::all(20 * i + 10));
      writer.write(frame);
    }
  }
  VideoSourceParams p;
  p.path = path;
  p.grey = true;
  VideoSource source(p);
  const auto frames = RunToEnd(source);
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(kFrames));
  EXPECT_TRUE(source.end_of_stream());
  for (int i = 0; i < kFrames; ++i) {
    const CameraFrame& f = frames[static_cast<std::size_t>(i)].payload;
    EXPECT_EQ(f.image.width(), 160);
    // Container time: 10 frames per second from the first frame (graph time 0).
    EXPECT_NEAR(static_cast<double>(f.capture_ns), i * 100e6, 1e6) << i;
    EXPECT_NEAR(cv::mean(f.image.View())[0], 20 * i + 10, 3) << i;  // MJPG is lossy
  }
}

TEST(VideoSource, FullPoolDropsAndCountsFrames) {
  if (!std::filesystem::is_directory(kTutorial)) GTEST_SKIP() << kTutorial << " is absent";
  VideoSourceParams p;
  p.path = kTutorial;
  p.pool_slots = 2;
  VideoSource source(p);
  const auto frames = RunToEnd(source);  // the harness keeps every frame it receives
  EXPECT_EQ(frames.size(), 2u);
  EXPECT_EQ(source.dropped_frames(), 3u);
  EXPECT_EQ(source.pool().stats().exhausted, 3u);
}

TEST(VideoSource, UnreadableInputsAreConfigErrorsNamingThePath) {
  VideoSourceParams p;
  p.path = testing::TempPath("missing.mp4");
  VideoSource missing(p);
  std::string error = ConfigErrorOf(missing);
  EXPECT_NE(error.find(p.path), std::string::npos) << error;
  EXPECT_NE(error.find("no such file"), std::string::npos) << error;

  p.path = testing::TempPath("not_a_video.avi");
  std::ofstream(p.path) << "this is text, not a video\n";
  VideoSource text(p);
  error = ConfigErrorOf(text);
  EXPECT_NE(error.find(p.path), std::string::npos) << error;

  p.path = testing::TempPath("empty_folder");
  std::filesystem::create_directories(p.path);
  VideoSource empty(p);
  error = ConfigErrorOf(empty);
  EXPECT_NE(error.find("no image files"), std::string::npos) << error;

  p.path = testing::TempPath("nothing") + "/*.png";
  VideoSource glob(p);
  error = ConfigErrorOf(glob);
  EXPECT_NE(error.find("no image files"), std::string::npos) << error;

  // A corrupt image inside a sequence is counted and skipped.
  const std::string folder = testing::TempPath("seq");
  std::filesystem::create_directories(folder);
  cv::imwrite(folder + "/a.png", cv::Mat(8, 8, CV_8UC1, cv::Scalar(1)));
  std::ofstream(folder + "/b.png") << "broken";
  cv::imwrite(folder + "/c.png", cv::Mat(8, 8, CV_8UC1, cv::Scalar(3)));
  p.path = folder;
  VideoSource seq(p);
  const auto frames = RunToEnd(seq);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(seq.metrics().bad_inputs.Get(), 1u);
}

TEST(VideoSourceParams, Validate) {
  VideoSourceParams p;
  EXPECT_NO_THROW(ValidateParams(p));
  p.rate_hz = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "rate_hz", "rate_hz = -1: must be in [0, 10000] Hz");
  p = VideoSourceParams();
  p.pool_slots = 1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "pool_slots", "pool_slots = 1: must be in [2, 1024]");
}

}  // namespace
}  // namespace vtp
