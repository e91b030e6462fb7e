#include "stages/vision/video_source.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/check.h"
#include "pipeline/config_error.h"

namespace vtp {

namespace {

constexpr double kSequenceStampHz = 30;

bool IsImageFile(const std::filesystem::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  static constexpr std::string_view kExtensions[] = {".jpg",  ".jpeg", ".png", ".bmp", ".tif",
                                                     ".tiff", ".pgm",  ".ppm", ".pbm", ".webp"};
  return std::find(std::begin(kExtensions), std::end(kExtensions), ext) != std::end(kExtensions);
}

bool IsGlob(const std::string& path) { return path.find_first_of("*?[") != std::string::npos; }

}  // namespace

std::vector<std::string> ListImageSequence(const std::string& folder_or_glob) {
  std::vector<std::string> files;
  std::error_code ec;
  if (std::filesystem::is_directory(folder_or_glob, ec)) {
    for (const auto& entry : std::filesystem::directory_iterator(folder_or_glob, ec)) {
      if (entry.is_regular_file(ec) && IsImageFile(entry.path()))
        files.push_back(entry.path().string());
    }
  } else if (IsGlob(folder_or_glob)) {
    std::vector<cv::String> matches;
    try {
      cv::glob(folder_or_glob, matches, /*recursive=*/false);
    } catch (const cv::Exception&) {
      matches.clear();  // cv::glob throws when the folder does not exist
    }
    for (const cv::String& m : matches) {
      if (IsImageFile(m)) files.push_back(m);
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

VideoSource::VideoSource(const Params& p)
    : params_(p),
      period_ns_(p.rate_hz > 0 ? static_cast<std::int64_t>(std::llround(1e9 / p.rate_hz)) : 0),
      capture_clock_(p.capture_clock == "driver"   ? CaptureClock::kDriver
                     : p.capture_clock == "device" ? CaptureClock::kDevice
                                                   : CaptureClock::kRead) {}

std::string VideoSource::InputName() const {
  return params_.path.empty() ? "camera device " + std::to_string(params_.device)
                              : "'" + params_.path + "'";
}

void VideoSource::Start() {
  if (!params_.camera_file.empty()) {
    intrinsics_ = LoadCameraModel(params_.camera_file, params_.camera_name);
  } else {
    intrinsics_.name.assign(params_.camera_name);
  }
  const std::string field = params_.path.empty() ? "device" : "path";
  std::error_code ec;
  if (capture_clock_ == CaptureClock::kDevice) {
    DeviceClockSync::Options options;
    options.ticks_per_s = 1e6;  // CAP_PROP_POS_MSEC, taken to the µs
    clock_sync_ = std::make_unique<DeviceClockSync>(options);
  }
  if (params_.path.empty()) {
    mode_ = Mode::kDevice;
    if (!capture_.open(params_.device)) {
      throw ConfigError(field, "VideoSource: cannot open " + InputName());
    }
    if (params_.width_px > 0) capture_.set(cv::CAP_PROP_FRAME_WIDTH, params_.width_px);
    if (params_.height_px > 0) capture_.set(cv::CAP_PROP_FRAME_HEIGHT, params_.height_px);
  } else if (std::filesystem::is_directory(params_.path, ec) || IsGlob(params_.path)) {
    mode_ = Mode::kSequence;
    files_ = ListImageSequence(params_.path);
    if (capture_clock_ != CaptureClock::kRead) {
      throw ConfigError("capture_clock", "VideoSource: " + InputName() +
                                             " is an image sequence, which has no capture "
                                             "clock: use read, or a device or video file");
    }
    if (files_.empty()) {
      throw ConfigError(
          field, "VideoSource: path " + InputName() + ": no image files (" +
                     (IsGlob(params_.path) ? "the glob matches none" : "folder has none") + ")");
    }
  } else {
    mode_ = Mode::kVideo;
    if (!std::filesystem::is_regular_file(params_.path, ec)) {
      throw ConfigError(field, "VideoSource: path " + InputName() + ": no such file or folder");
    }
    bool opened = false;
    try {
      opened = capture_.open(params_.path);
    } catch (const cv::Exception&) {
      opened = false;
    }
    if (!opened) {
      throw ConfigError(field, "VideoSource: path " + InputName() +
                                   ": cannot be opened as a video by cv::VideoCapture");
    }
  }
  // The first frame fixes the format of the pool.
  if (!ReadNext(&pending_stream_ns_)) {
    throw ConfigError(field, "VideoSource: " + InputName() + ": no readable frame");
  }
  have_pending_ = true;
  const int channels = params_.grey ? 1 : 3;
  pool_ = ImagePool::Create({raw_.cols, raw_.rows, channels}, params_.pool_slots);
  if (intrinsics_.width == 0) intrinsics_.width = raw_.cols;
  if (intrinsics_.height == 0) intrinsics_.height = raw_.rows;
}

bool VideoSource::ReadNext(std::int64_t* stream_ns) {
  const std::int64_t next_index = index_ + (have_pending_ ? 1 : 0);
  if (mode_ == Mode::kSequence) {
    bool got = false;
    while (!got && next_file_ < files_.size()) {
      raw_ =
          cv::imread(files_[next_file_++], params_.grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
      got = !raw_.empty();
      if (!got) CountBadInput();  // an unreadable image file: skipped
    }
    if (!got) return false;
    const double hz = params_.rate_hz > 0 ? params_.rate_hz : kSequenceStampHz;
    *stream_ns =
        static_cast<std::int64_t>(std::llround(static_cast<double>(next_index) * 1e9 / hz));
    return true;
  }
  if (!capture_.read(raw_) || raw_.empty()) return false;
  backend_ms_ = capture_.get(cv::CAP_PROP_POS_MSEC);
  if (params_.rate_hz > 0) {
    *stream_ns = next_index * period_ns_;
  } else if (mode_ == Mode::kVideo) {
    *stream_ns = static_cast<std::int64_t>(std::llround(capture_.get(cv::CAP_PROP_POS_MSEC) * 1e6));
  } else {
    *stream_ns = -1;  // device: the read time
  }
  return true;
}

void VideoSource::Process() {
  std::int64_t stream_ns = pending_stream_ns_;
  if (!have_pending_ && !ReadNext(&stream_ns)) {
    Finish();
    return;
  }
  have_pending_ = false;
  const std::int64_t now = NowNs();
  if (start_ns_ < 0) start_ns_ = now;
  const std::int64_t capture_ns = CaptureNs(stream_ns, now);
  const std::int64_t index = index_++;

  const ImageFormat& format = pool_->format();
  if (raw_.cols != format.width || raw_.rows != format.height) {
    CountBadInput();  // a frame of another size than the first
    return;
  }
  CameraFrame frame;
  frame.image = pool_->Acquire();
  if (frame.image.empty()) {
    dropped_frames_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  cv::Mat view = frame.image.MutableView();
  if (raw_.channels() == format.channels) {
    raw_.copyTo(view);
  } else if (format.channels == 1) {
    cv::cvtColor(raw_, view, raw_.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  } else {
    cv::cvtColor(raw_, view, raw_.channels() == 4 ? cv::COLOR_BGRA2BGR : cv::COLOR_GRAY2BGR);
  }
  VTP_CHECK(view.data == frame.image.data());  // copied in place, not reallocated
  frame.camera_id = static_cast<std::uint32_t>(params_.camera_id);
  frame.capture_ns = capture_ns;
  frame.index = index;
  frame.intrinsics = intrinsics_;
  frames.Emit(std::move(frame), capture_clock_ == CaptureClock::kRead ? now : capture_ns);
}

std::int64_t VideoSource::CaptureNs(std::int64_t stream_ns, std::int64_t read_ns) {
  if (clock_sync_) {
    const double us = std::round(backend_ms_ * 1e3);
    if (!(us >= 0 && us < 9e18)) {  // NaN or negative: no device time
      clock_rejects_.fetch_add(1, std::memory_order_relaxed);
      return read_ns;
    }
    const std::int64_t host_ns = clock_sync_->HostNs(static_cast<std::uint64_t>(us), read_ns);
    const DeviceClockSync::Counters& c = clock_sync_->counters();
    clock_outliers_.store(c.early_outliers + c.late_outliers, std::memory_order_relaxed);
    clock_resets_.store(c.resets, std::memory_order_relaxed);
    return host_ns;
  }
  if (capture_clock_ == CaptureClock::kDriver) {
    constexpr std::int64_t kMaxAgeNs = 1'000'000'000;
    const double ns = std::round(backend_ms_ * 1e6);
    if (ns >= static_cast<double>(read_ns - kMaxAgeNs) && ns <= static_cast<double>(read_ns)) {
      return static_cast<std::int64_t>(ns);
    }
    clock_rejects_.fetch_add(1, std::memory_order_relaxed);
    return read_ns;
  }
  return stream_ns >= 0 ? start_ns_ + stream_ns : read_ns;
}

std::vector<Stage::NamedCount> VideoSource::ExtraCounters() const {
  std::vector<NamedCount> counts = {{"dropped_frames", dropped_frames()}};
  if (capture_clock_ != CaptureClock::kRead) counts.push_back({"clock_rejects", clock_rejects()});
  if (clock_sync_) {
    counts.push_back({"clock_outliers", clock_outliers()});
    counts.push_back({"clock_resets", clock_resets()});
  }
  return counts;
}

void VideoSource::Stop() { capture_.release(); }

}  // namespace vtp
