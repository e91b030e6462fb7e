// VideoSource: image folders and globs, a video written here, end of stream, bad inputs.
#include "stages/vision/video_source.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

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

/// A 30 fps MJPG clip of `frames` small frames, written here.
std::string WriteClip(const std::string& name, int frames) {
  const std::string path = testing::TempPath(name);
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, cv::Size(64, 48));
  EXPECT_TRUE(writer.isOpened()) << "cv::VideoWriter cannot write MJPG .avi here";
  for (int i = 0; i < frames; ++i) writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(i % 250)));
  return path;
}

// capture_clock device: the backend's stamps (here the clip's presentation times, 33.3 ms
// apart, as a camera's own clock would give) are mapped onto the host clock while the
// reads arrive late by a fixed 4 ms transport plus exponential jitter (mean 1 ms) and a
// 30 ms stall every 20th frame. From 2 s on, the mapped capture times follow the camera's
// clock within 0.3 ms (typically 20-50 µs: at 30 frames a second the lower envelope has
// few points, so a hull edge can be short and its slope off), where the read times are
// off by up to the stalls. The fixed 4 ms cannot be seen (pipeline/device_clock_sync.h).
TEST(VideoSource, CaptureClockDeviceMapsTheCamerasOwnTimesOntoTheHost) {
  constexpr int kFrames = 150;
  VideoSourceParams p;
  p.path = WriteClip("device_clock.avi", kFrames);
  p.capture_clock = "device";
  p.pool_slots = kFrames;  // every frame held by the test
  VideoSource source(p);
  testing::StageHarness h(source, 256);
  h.Watch<CameraFrame>("frames");
  constexpr std::int64_t kStartNs = 50'000'000'000, kTransportNs = 4'000'000;
  const double period_ns = 1e9 / 30;
  std::mt19937 rng(7);
  std::exponential_distribution<double> jitter_ns(1.0 / 1e6);
  std::vector<std::int64_t> sampled_ns;
  for (int i = 0; i < kFrames; ++i) {
    const std::int64_t sampled = kStartNs + std::llround(i * period_ns);
    const double late = kTransportNs + jitter_ns(rng) + (i % 20 == 19 ? 30e6 : 0);
    h.SetTimeNs(sampled + std::llround(late));
    h.Process();
    sampled_ns.push_back(sampled + kTransportNs);  // the transport's fixed part is not seen
  }
  const auto frames = h.Drain<CameraFrame>("frames");
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(kFrames));
  std::vector<double> mapped_error, read_error;
  for (int i = 60; i < kFrames; ++i) {  // after 2 s of frames
    const Message<CameraFrame>& m = frames[static_cast<std::size_t>(i)];
    EXPECT_EQ(m.origin_ns, m.payload.capture_ns) << i;
    EXPECT_LE(m.payload.capture_ns, m.stamp_ns) << i;  // never after its read
    mapped_error.push_back(std::abs(double(m.payload.capture_ns - sampled_ns[i])));
    read_error.push_back(std::abs(double(m.stamp_ns - sampled_ns[i])));
  }
  std::sort(mapped_error.begin(), mapped_error.end());
  std::sort(read_error.begin(), read_error.end());
  const double mapped_median = mapped_error[mapped_error.size() / 2];
  EXPECT_LE(mapped_error.back(), 300e3) << "worst mapped error " << mapped_error.back() << " ns";
  EXPECT_LE(mapped_median, 60e3) << "median mapped error " << mapped_median << " ns";
  EXPECT_GE(read_error.back(), 30e6);  // the stalls, which the mapping removes
  EXPECT_EQ(source.clock_rejects(), 0u);
  EXPECT_EQ(source.clock_resets(), 0u);
  std::printf(
      "device clock after 2 s: mapped error median %.1f us, worst %.1f us; read time "
      "median %.1f us, worst %.1f us\n",
      mapped_median * 1e-3, mapped_error.back() * 1e-3, read_error[read_error.size() / 2] * 1e-3,
      read_error.back() * 1e-3);
}

// capture_clock driver: the backend's stamp is taken as host steady time when it lies in
// the second before the read (V4L2's CLOCK_MONOTONIC stamps do); a backend on another
// clock (a file's presentation times read at 100 s) is caught, counted, and the read time
// used.
TEST(VideoSource, CaptureClockDriverTakesHostStampsAndRejectsOthers) {
  constexpr int kFrames = 20;
  const double period_ns = 1e9 / 30;
  VideoSourceParams p;
  p.path = WriteClip("driver_clock.avi", kFrames);
  p.capture_clock = "driver";
  p.pool_slots = kFrames;
  {
    VideoSource source(p);
    testing::StageHarness h(source, 64);
    h.Watch<CameraFrame>("frames");
    for (int i = 0; i < kFrames; ++i) {  // the graph's clock is the clip's: stamps accepted
      h.SetTimeNs(std::llround(i * period_ns) + 2'500'000);
      h.Process();
    }
    const auto frames = h.Drain<CameraFrame>("frames");
    ASSERT_EQ(frames.size(), static_cast<std::size_t>(kFrames));
    for (int i = 0; i < kFrames; ++i) {
      const Message<CameraFrame>& m = frames[static_cast<std::size_t>(i)];
      EXPECT_NEAR(double(m.payload.capture_ns), i * period_ns, 1e3) << i;  // ms, as OpenCV gives
      EXPECT_EQ(m.origin_ns, m.payload.capture_ns) << i;
    }
    EXPECT_EQ(source.clock_rejects(), 0u);
  }
  VideoSource source(p);
  testing::StageHarness h(source, 64);
  h.Watch<CameraFrame>("frames");
  for (int i = 0; i < kFrames; ++i) {
    h.SetTimeNs(100'000'000'000 + i * 40'000'000);
    h.Process();
  }
  const auto frames = h.Drain<CameraFrame>("frames");
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(kFrames));
  for (const Message<CameraFrame>& m : frames) EXPECT_EQ(m.payload.capture_ns, m.stamp_ns);
  EXPECT_EQ(source.clock_rejects(), static_cast<std::uint64_t>(kFrames));
}

TEST(VideoSource, CaptureClockOtherThanReadNeedsADeviceOrAVideo) {
  VideoSourceParams p;
  p.path = kTutorial;
  p.capture_clock = "device";
  VideoSource seq(p);
  EXPECT_CONFIG_ERROR(seq.Start(), "capture_clock",
                      "is an image sequence, which has no capture clock");
}

TEST(VideoSourceParams, Validate) {
  VideoSourceParams p;
  EXPECT_NO_THROW(ValidateParams(p));
  p.rate_hz = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "rate_hz", "rate_hz = -1: must be in [0, 10000] Hz");
  p = VideoSourceParams();
  p.pool_slots = 1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "pool_slots", "pool_slots = 1: must be in [2, 1024]");
  p = VideoSourceParams();
  p.capture_clock = "camera";
  EXPECT_CONFIG_ERROR(ValidateParams(p), "capture_clock", "one of: read, driver, device");
}

}  // namespace
}  // namespace vtp
