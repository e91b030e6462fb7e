#pragma once
/// @file
/// VideoSource: frames from a camera device, a video file or an image sequence (a folder
/// of images or a glob such as `shots/*.png`, sorted by name) through cv::VideoCapture
/// and cv::imread, copied into pooled images (no allocation per frame once started).
///
/// Timestamps, by `capture_clock`:
/// - `read` (the default): CameraFrame::capture_ns on the graph clock from the first
///   frame: with rate_hz > 0, index / rate_hz; with rate_hz 0, the container's
///   presentation time for a video file, the read time for a device and index / 30 Hz
///   for an image sequence. origin_ns is the read time.
/// - `driver`: capture_ns = origin_ns = the backend's own frame timestamp
///   (CAP_PROP_POS_MSEC), taken as a time on the host's steady clock: V4L2 stamps each
///   buffer on CLOCK_MONOTONIC when the frame is captured, the clock the real-time graph
///   reads, so latency figures include exposure-to-read (USB transfer, decode, queues).
///   A stamp that is not in the last second before the read (a backend on another clock)
///   is counted in clock_rejects() and the read time used instead.
/// - `device`: the backend's timestamp taken as the camera's own clock (any epoch, µs
///   resolution, drifting) and mapped onto the host clock by DeviceClockSync
///   (pipeline/device_clock_sync.h), for backends that pass a camera's own stamps.
/// An image sequence has no capture clock: `driver` and `device` need a device or a
/// video file. The source is paced at rate_hz (0: as fast as frames come, which for a
/// device is the camera's own rate). At the end of a file or sequence it calls Finish(),
/// so the graph drains and stops. An input that cannot be opened is a ConfigError at
/// Start naming the path; a frame of another size than the first, or an unreadable
/// image in a sequence, is counted (bad_inputs) and skipped; a full pool drops the
/// frame and counts it (dropped_frames()).
///
/// Ports: out `frames` (CameraFrame).
///
///   video:
///     kind: VideoSource
///     params: {path: ../shared/data/aruco-tutorial, rate_hz: 10,
///              camera_file: ../shared/data/aruco-tutorial/tutorial_camera_params.yml}

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/videoio.hpp>

#include "pipeline/device_clock_sync.h"
#include "pipeline/stage.h"
#include "stages/vision/camera_frame.h"
#include "stages/vision/image_pool.h"

namespace vtp {

struct VideoSourceParams {
  std::string path;  ///< video file, folder or glob; empty: `device`
  int device = 0;
  double rate_hz = 0;
  bool grey = false;
  std::string camera_file;
  std::string camera_name = "video";
  int camera_id = 0;
  int pool_slots = 16;
  int width_px = 0;  ///< device only: requested size (0: the device's default)
  int height_px = 0;
  std::string capture_clock = "read";

  template <class V>
  void Visit(V& v) {
    v("path", path,
      "video file, folder of images or glob (e.g. shots/*.png), sorted by name; "
      "empty: open camera `device`")
        .Satisfies("without a leading space",
                   [](const std::string& s) { return s.empty() || !s.starts_with(' '); });
    v("device", device, "camera device index for cv::VideoCapture when path is empty")
        .InRange(0, 63);
    v("rate_hz", rate_hz,
      "pacing and timestamps index / rate; 0: container time (video), read time (device), "
      "30 Hz stamps for image sequences, free-running")
        .InRange(0, 10000);
    v("grey", grey, "convert frames to 8-bit grey (else BGR as read)");
    v("camera_file", camera_file, "OpenCV calibration YAML for CameraFrame.intrinsics (optional)");
    v("camera_name", camera_name, "intrinsics name when there is no camera_file")
        .Satisfies("at most 31 characters", [](const std::string& s) { return s.size() <= 31; });
    v("camera_id", camera_id, "CameraFrame.camera_id").InRange(0, 999'999);
    v("pool_slots", pool_slots, "pooled images: must cover every frame held downstream")
        .InRange(2, 1024);
    v("width_px", width_px, "device only: requested frame width; 0: the device's default")
        .InRange(0, 8192);
    v("height_px", height_px, "device only: requested frame height; 0: the device's default")
        .InRange(0, 8192);
    v("capture_clock", capture_clock,
      "what stamps a frame: read (the read time; stream time for files and rate_hz), driver "
      "(the backend's buffer time: V4L2's is the host steady clock) or device (the "
      "backend's time as the camera's own clock, mapped by DeviceClockSync)")
        .OneOf({"read", "driver", "device"});
  }
};

/// The sorted image files of a folder or a glob pattern (extensions jpg, jpeg, png, bmp,
/// tif, tiff, pgm, ppm, pbm, webp; case-insensitive). Empty when none match.
std::vector<std::string> ListImageSequence(const std::string& folder_or_glob);

class VideoSource final : public StageOf<VideoSource> {
 public:
  using Params = VideoSourceParams;
  static constexpr std::string_view kKind = "VideoSource";
  static constexpr std::string_view kDoc =
      "camera frames from a device, a video file or an image sequence (folder or glob), "
      "pooled; finishes at the end of the stream";

  explicit VideoSource(const Params& p);
  std::int64_t period_ns() const override { return period_ns_; }
  /// Opens the input and reads its first frame. @throws ConfigError naming the path.
  void Start() override;
  void Process() override;
  void Stop() override;

  std::uint64_t dropped_frames() const { return dropped_frames_.load(std::memory_order_relaxed); }
  /// capture_clock driver: stamps not in the second before their read (read time used).
  std::uint64_t clock_rejects() const { return clock_rejects_.load(std::memory_order_relaxed); }
  /// capture_clock device: frames the estimator rejected as outliers, and its restarts.
  std::uint64_t clock_outliers() const { return clock_outliers_.load(std::memory_order_relaxed); }
  std::uint64_t clock_resets() const { return clock_resets_.load(std::memory_order_relaxed); }
  std::vector<NamedCount> ExtraCounters() const override;
  std::int64_t frames_read() const { return index_; }
  /// The pool (after Start).
  const ImagePool& pool() const { return *pool_; }

  OutputPort<CameraFrame> frames{*this, "frames"};

 private:
  enum class Mode { kDevice, kVideo, kSequence };
  enum class CaptureClock { kRead, kDriver, kDevice };  ///< params_.capture_clock, parsed
  /// Reads the next frame into raw_ (and its stream time); false at the end.
  bool ReadNext(std::int64_t* stream_ns);
  /// capture_ns and origin_ns of the frame in raw_, read at `read_ns`, by capture_clock.
  std::int64_t CaptureNs(std::int64_t stream_ns, std::int64_t read_ns);
  std::string InputName() const;

  Params params_;
  std::int64_t period_ns_;
  CaptureClock capture_clock_;
  Mode mode_ = Mode::kDevice;
  cv::VideoCapture capture_;
  std::vector<std::string> files_;
  std::size_t next_file_ = 0;
  CameraModel intrinsics_;
  std::shared_ptr<ImagePool> pool_;
  cv::Mat raw_, converted_;
  bool have_pending_ = false;  ///< raw_ holds the first frame, read at Start
  std::int64_t pending_stream_ns_ = 0;
  double backend_ms_ = 0;  ///< CAP_PROP_POS_MSEC of the frame in raw_ (also the pending one)
  std::int64_t start_ns_ = -1;
  std::int64_t index_ = 0;
  std::atomic<std::uint64_t> dropped_frames_{0};
  std::atomic<std::uint64_t> clock_rejects_{0};
  std::atomic<std::uint64_t> clock_outliers_{0};  // copies of clock_sync_'s counters, for
  std::atomic<std::uint64_t> clock_resets_{0};    // the stats thread
  std::unique_ptr<DeviceClockSync> clock_sync_;
};

}  // namespace vtp
