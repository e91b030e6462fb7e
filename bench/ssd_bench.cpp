/// @file
/// SSD patch tracking, µs per frame for 1 to 8 patches of 32 and 64 px, side by side on
/// the same frames with OpenCV's cv::findTransformECC and (when ViSP was found at
/// configure time) ViSP's vpTemplateTrackerSSDInverseCompositional; all three estimate an
/// affine warp.
///
/// Frames: 60 frames of 640 × 480, the ArUco tutorial photograph moved by a closed affine
/// path (a 12 px circle, ±3° of rotation, ±2 % of scale), so that the sequence loops
/// without a jump (1.3 px per frame). Patches: the 8 most textured boxes (smallest
/// eigenvalue of the structure tensor) at least half a side apart.
///
/// Settings: vtp — 3 pyramid levels, ≤ 30 iterations per level, ε 0.01 px, the image
/// pyramid built on each patch's region only. ViSP — 3 pyramid levels down to level 0,
/// sampling 1 × 1, ≤ 30 iterations (its pyramid is of the whole image, per tracker).
/// ECC — MOTION_AFFINE, ≤ 30 iterations, ε 0.001, Gaussian 5 (OpenCV's default), on the
/// predicted box plus 16 px (the same margin as vtp's region), from the last warp.
///
/// Convergence: before timing, each tracker follows every patch through two loops of the
/// sequence; a patch-frame converges when its centre's displacement since frame 0 is within
/// 0.5 px of the true displacement (convention-free: each tracker's own centre definition
/// cancels). The table after the runs gives µs/frame, the ratios (peer / vtp) and the
/// convergence rates.

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "stages/ssd/ssd_patch_tracker.h"
#include "stages/ssd/ssd_warp.h"

#ifdef VTP_HAVE_VISP
#include "bench/ssd_bench_visp.h"
#endif

namespace vtp {
namespace {

constexpr int kFrames = 60;
constexpr int kMaxPatches = 8;
constexpr int kSides[] = {32, 64};
constexpr double kConvergedPx = 0.5;

struct Sequence {
  std::vector<cv::Mat> frames;
  std::vector<Eigen::Matrix3d> motion;  // frame k = frame 0's scene moved by motion[k]
#ifdef VTP_HAVE_VISP
  std::vector<std::shared_ptr<const bench::VispImage>> visp_frames;
#endif
};

Eigen::Matrix3d MotionAt(int k, double cx, double cy) {
  const double phase = 2 * M_PI * k / kFrames;
  const double angle = 0.0524 * std::sin(phase);
  const double scale = 1 + 0.02 * std::sin(2 * phase);
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  m.topLeftCorner<2, 2>() << scale * std::cos(angle), -scale * std::sin(angle),
      scale * std::sin(angle), scale * std::cos(angle);
  const Eigen::Vector2d c(cx, cy);
  m.topRightCorner<2, 1>() = c - m.topLeftCorner<2, 2>() * c +
                             Eigen::Vector2d(12 * std::cos(phase) - 12, 12 * std::sin(phase));
  return m;
}

const Sequence& GetSequence() {
  static const Sequence seq = [] {
    Sequence s;
    const char* path = "../shared/data/aruco-tutorial/singlemarkersoriginal.jpg";
    const cv::Mat photo = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (photo.empty()) {
      std::fprintf(stderr, "ssd_bench: cannot read %s (run from the project root)\n", path);
      std::exit(1);
    }
    for (int k = 0; k < kFrames; ++k) {
      const Eigen::Matrix3d m = MotionAt(k, photo.cols / 2.0, photo.rows / 2.0);
      cv::Mat a(2, 3, CV_64F);
      for (int i = 0; i < 2; ++i) {
        for (int j = 0; j < 3; ++j) a.at<double>(i, j) = m(i, j);
      }
      cv::Mat frame;
      cv::warpAffine(photo, frame, a, photo.size(), cv::INTER_CUBIC, cv::BORDER_REPLICATE);
      s.frames.push_back(frame);
      s.motion.push_back(m);
#ifdef VTP_HAVE_VISP
      s.visp_frames.push_back(bench::ToVispImage(frame));
#endif
    }
    return s;
  }();
  return seq;
}

/// The kMaxPatches most textured boxes of `side` px, at least side/2 apart, away from
/// the border by the motion's reach.
std::vector<cv::Rect> PickBoxes(const cv::Mat& image, int side) {
  cv::Mat eig;
  cv::cornerMinEigenVal(image, eig, 5, 3);
  struct Candidate {
    double score;
    cv::Rect box;
  };
  std::vector<Candidate> candidates;
  const int border = 48;
  for (int y = border; y + side + border < image.rows; y += 8) {
    for (int x = border; x + side + border < image.cols; x += 8) {
      const cv::Rect box(x, y, side, side);
      candidates.push_back({cv::mean(eig(box))[0], box});
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  std::vector<cv::Rect> boxes;
  for (const Candidate& c : candidates) {
    bool far = true;
    for (const cv::Rect& b : boxes) {
      far = far && (std::abs(b.x - c.box.x) >= side / 2 || std::abs(b.y - c.box.y) >= side / 2);
    }
    if (far) boxes.push_back(c.box);
    if (static_cast<int>(boxes.size()) == kMaxPatches) break;
  }
  return boxes;
}

const std::vector<cv::Rect>& Boxes(int side) {
  static std::map<int, std::vector<cv::Rect>> cache;
  auto it = cache.find(side);
  if (it == cache.end()) it = cache.emplace(side, PickBoxes(GetSequence().frames[0], side)).first;
  return it->second;
}

Eigen::Vector2d TrueDisplacement(const cv::Rect& box, int k) {
  const Eigen::Vector2d c(box.x + 0.5 * (box.width - 1), box.y + 0.5 * (box.height - 1));
  return ssd::ApplyWarp(GetSequence().motion[k], c) - c;
}

// ---- The three trackers behind one interface: Init on frame 0, Track(k) → centre. ----

class Tracker {
 public:
  virtual ~Tracker() = default;
  virtual Eigen::Vector2d Track(int k) = 0;
};

class VtpTracker final : public Tracker {
 public:
  explicit VtpTracker(const cv::Rect& box) : tracker_(Options()) {
    tracker_.Init(GetSequence().frames[0], box);
  }
  Eigen::Vector2d Track(int k) override {
    return tracker_.Track(GetSequence().frames[k]).center_px;
  }

 private:
  static ssd::SsdOptions Options() {
    ssd::SsdOptions o;
    o.warp = WarpKind::kAffine;
    o.pyramid_levels = 3;
    o.max_iterations = 30;
    return o;
  }
  ssd::SsdPatchTracker tracker_;
};

class EccTracker final : public Tracker {
 public:
  explicit EccTracker(const cv::Rect& box)
      : templ_(GetSequence().frames[0](box).clone()), box_(box) {
    warp_ = (cv::Mat_<float>(2, 3) << 1, 0, box.x, 0, 1, box.y);
  }
  Eigen::Vector2d Track(int k) override {
    const cv::Mat& frame = GetSequence().frames[k];
    const float cx = 0.5f * (box_.width - 1);
    const float cy = 0.5f * (box_.height - 1);
    const auto centre = [&](const cv::Mat& w) {
      return Eigen::Vector2d(w.at<float>(0, 0) * cx + w.at<float>(0, 1) * cy + w.at<float>(0, 2),
                             w.at<float>(1, 0) * cx + w.at<float>(1, 1) * cy + w.at<float>(1, 2));
    };
    const Eigen::Vector2d c = centre(warp_);
    const int half = box_.width / 2 + 16;
    const cv::Rect roi = cv::Rect(static_cast<int>(c.x()) - half, static_cast<int>(c.y()) - half,
                                  2 * half, 2 * half) &
                         cv::Rect(0, 0, frame.cols, frame.rows);
    warp_roi_ = warp_.clone();
    warp_roi_.at<float>(0, 2) -= roi.x;
    warp_roi_.at<float>(1, 2) -= roi.y;
    try {
      cv::findTransformECC(
          templ_, frame(roi), warp_roi_, cv::MOTION_AFFINE,
          cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 1e-3),
          cv::noArray(), 5);
      warp_roi_.at<float>(0, 2) += roi.x;
      warp_roi_.at<float>(1, 2) += roi.y;
      warp_roi_.copyTo(warp_);
    } catch (const cv::Exception&) {
      // Did not converge: keep the last warp (counted by the convergence pass).
    }
    return centre(warp_);
  }

 private:
  cv::Mat templ_;
  cv::Rect box_;
  cv::Mat warp_;
  cv::Mat warp_roi_;
};

#ifdef VTP_HAVE_VISP
class VispTracker final : public Tracker {
 public:
  explicit VispTracker(const cv::Rect& box) : tracker_(*GetSequence().visp_frames[0], box, 3, 30) {}
  Eigen::Vector2d Track(int k) override {
    const std::array<double, 2> c = tracker_.Track(*GetSequence().visp_frames[k]);
    return Eigen::Vector2d(c[0], c[1]);
  }

 private:
  bench::VispAffineTracker tracker_;
};
#endif

enum class Method { kVtp, kEcc, kVisp };
const char* MethodName(Method m) {
  return m == Method::kVtp ? "vtp" : m == Method::kEcc ? "ECC" : "ViSP";
}

std::unique_ptr<Tracker> MakeTracker(Method m, const cv::Rect& box) {
  switch (m) {
    case Method::kVtp:
      return std::make_unique<VtpTracker>(box);
    case Method::kEcc:
      return std::make_unique<EccTracker>(box);
    case Method::kVisp:
#ifdef VTP_HAVE_VISP
      return std::make_unique<VispTracker>(box);
#else
      break;
#endif
  }
  return nullptr;
}

/// Fraction of patch-frames over two loops whose displacement is within kConvergedPx.
double ConvergenceRate(Method m, int side) {
  int ok = 0;
  int total = 0;
  for (const cv::Rect& box : Boxes(side)) {
    std::unique_ptr<Tracker> t = MakeTracker(m, box);
    const Eigen::Vector2d c0 = t->Track(0);
    for (int step = 1; step < 2 * kFrames; ++step) {
      const int k = step % kFrames;
      const Eigen::Vector2d d = t->Track(k) - c0;
      ok += (d - TrueDisplacement(box, k)).norm() < kConvergedPx;
      ++total;
    }
  }
  return total == 0 ? 0 : double(ok) / total;
}

void BM_Track(benchmark::State& state, Method m) {
  const int patches = static_cast<int>(state.range(0));
  const int side = static_cast<int>(state.range(1));
  std::vector<std::unique_ptr<Tracker>> trackers;
  for (int i = 0; i < patches; ++i) trackers.push_back(MakeTracker(m, Boxes(side)[i]));
  int k = 0;
  for (auto _ : state) {
    k = k + 1 == kFrames ? 0 : k + 1;
    for (auto& t : trackers) benchmark::DoNotOptimize(t->Track(k));
  }
  state.SetItemsProcessed(state.iterations());
}

class CapturingReporter : public benchmark::ConsoleReporter {
 public:
  explicit CapturingReporter(OutputOptions options) : ConsoleReporter(options) {}
  void ReportRuns(const std::vector<Run>& reports) override {
    for (const Run& run : reports) {
      if (!run.error_occurred)
        us_[run.run_name.str()] = run.GetAdjustedCPUTime();  // in kMicrosecond
    }
    ConsoleReporter::ReportRuns(reports);
  }
  double Us(const std::string& name) const {
    const auto it = us_.find(name);
    return it == us_.end() ? 0 : it->second;
  }

 private:
  std::map<std::string, double> us_;
};

}  // namespace
}  // namespace vtp

int main(int argc, char** argv) {
  using vtp::Method;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::vector<Method> methods = {Method::kVtp, Method::kEcc};
#ifdef VTP_HAVE_VISP
  methods.push_back(Method::kVisp);
#else
  std::printf("ssd_bench: ViSP not found at configure time, comparing with ECC only\n");
#endif
  std::map<std::pair<int, int>, double> rate;
  for (const int side : vtp::kSides) {
    for (const Method m : methods) rate[{int(m), side}] = vtp::ConvergenceRate(m, side);
  }
  const int counts[] = {1, 2, 4, 8};
  for (const int side : vtp::kSides) {
    for (const int n : counts) {
      for (const Method m : methods) {
        benchmark::RegisterBenchmark((std::string("Track/") + vtp::MethodName(m)).c_str(),
                                     [m](benchmark::State& s) { vtp::BM_Track(s, m); })
            ->Args({n, side})
            ->Unit(benchmark::kMicrosecond);
      }
    }
  }
  const bool color = isatty(fileno(stdout)) != 0;
  vtp::CapturingReporter reporter(color ? benchmark::ConsoleReporter::OO_ColorTabular
                                        : benchmark::ConsoleReporter::OO_Tabular);
  benchmark::RunSpecifiedBenchmarks(&reporter);

  std::printf(
      "\nCPU µs per frame (all patches), affine warp; ratio = peer / vtp (> 1: vtp faster)\n");
  std::printf("%-4s %-7s %10s %10s %10s %9s %9s\n", "side", "patches", "vtp", "ECC", "ViSP",
              "ECC/vtp", "ViSP/vtp");
  for (const int side : vtp::kSides) {
    for (const int n : counts) {
      const std::string suffix = "/" + std::to_string(n) + "/" + std::to_string(side);
      const double v = reporter.Us("Track/vtp" + suffix);
      const double e = reporter.Us("Track/ECC" + suffix);
      const double p = reporter.Us("Track/ViSP" + suffix);
      std::printf("%-4d %-7d %10.1f %10.1f %10.1f %9.1f %9.1f\n", side, n, v, e, p,
                  v > 0 ? e / v : 0, v > 0 ? p / v : 0);
    }
  }
  std::printf("\nConvergence (centre displacement within %.1f px, 8 patches x 119 frames)\n",
              vtp::kConvergedPx);
  for (const int side : vtp::kSides) {
    std::printf("%d px:", side);
    for (const Method m : methods) {
      std::printf("  %s %.1f%%", vtp::MethodName(m), 100 * rate[{int(m), side}]);
    }
    std::printf("\n");
  }
  benchmark::Shutdown();
  return 0;
}
