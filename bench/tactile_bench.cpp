/// @file
/// TaxelCalibration (with and without the crosstalk solve), ContactFeatures and ShearSlip
/// per frame at 8×8, 16×16, 32×32 and 64×64 taxels, and
/// side by side the same contact features computed the way an OpenCV user would:
/// cv::threshold → cv::connectedComponentsWithStats → per component, a mask
/// (cv::compare on the label ROI), the pressures under it (copyTo) and cv::moments, with
/// cv::minMaxLoc for the peak. Both compute the same definitions (pressure-weighted
/// centroid and central moments, orientation ½·atan2(2μ11, μ20 − μ02), eccentricity,
/// force Σp·A, area taxels·A, peak), and before anything is timed every frame's results
/// are checked equal (1e-6 relative; angles modulo π): the benchmark exits non-zero if not.
///
/// Frames: 64 per size, 1–3 elliptical Hertzian blobs (AddHertzBlob: pressure averaged
/// over each taxel) moving on closed paths, so the sequence loops without a jump, plus
/// 20 Pa Gaussian noise; 2 mm pitch. The vtp extractor runs with one threshold
/// (hysteresis_ratio 1, fixed threshold_pa, no noise estimate) so that OpenCV's single
/// cv::threshold matches it; the overlap matching of contacts to the previous frame still
/// runs and is timed. ShearSlip is timed on the ContactSets of the same sequence at
/// 1.9 kHz stamps. After the runs, a table of ns/frame and the OpenCV/vtp ratio, and one
/// of the calibration's ns/frame with and without the crosstalk solve and features (the
/// solve also alone).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "stages/tactile/calibration_core.h"
#include "stages/tactile/calibration_file.h"
#include "stages/tactile/calibration_fit.h"
#include "stages/tactile/contact_blob.h"
#include "stages/tactile/contact_features.h"
#include "stages/tactile/crosstalk.h"
#include "stages/tactile/shear_slip.h"

namespace vtp {
namespace {

constexpr int kSizes[] = {8, 16, 32, 64};
constexpr int kFrames = 64;
constexpr double kPitch = 0.002;
constexpr double kNoisePa = 20;
constexpr double kThresholdPa = 6 * kNoisePa;
constexpr double kRateHz = 1900;

struct Scene {
  int n = 0;
  std::vector<std::vector<float>> frames;
  TaxelGrid Grid(int k) const { return {n, n, kPitch, frames[static_cast<std::size_t>(k)]}; }
};

/// 1–3 blobs whose size scales with the array (radii of 2–7 taxels), on circular paths.
Scene MakeScene(int n) {
  Scene scene;
  scene.n = n;
  std::mt19937 rng(static_cast<std::uint32_t>(n));
  std::normal_distribution<float> noise(0.0f, static_cast<float>(kNoisePa));
  const double scale = (1.5 + 0.08 * n) * kPitch;  // blob semi-axis, m
  for (int k = 0; k < kFrames; ++k) {
    std::vector<float> values(static_cast<std::size_t>(n * n), 0.0f);
    const double phase = 2 * M_PI * k / kFrames;
    const double side = n * kPitch;
    // Blob 0 always; blob 1 in frames 0..47; blob 2 in frames 16..63.
    const HertzBlob blobs[3] = {
        {0.30 * side + 0.08 * side * std::cos(phase), 0.32 * side + 0.08 * side * std::sin(phase),
         1.5, 1.6 * scale, 1.0 * scale, 0.3 + phase},
        {0.72 * side, 0.30 * side + 0.05 * side * std::sin(phase), 0.8, 1.2 * scale, 0.9 * scale,
         -0.9},
        {0.55 * side + 0.06 * side * std::sin(phase), 0.74 * side, 0.5, 1.0 * scale, 0.7 * scale,
         1.2 - phase}};
    for (int b = 0; b < 3; ++b) {
      if ((b == 1 && k >= 48) || (b == 2 && k < 16)) continue;
      AddHertzBlob(blobs[b], n, n, kPitch, values, 8);
    }
    for (float& v : values) v += noise(rng);
    scene.frames.push_back(std::move(values));
  }
  return scene;
}

const Scene& SceneOf(int n) {
  static std::map<int, Scene> scenes;
  auto it = scenes.find(n);
  if (it == scenes.end()) it = scenes.emplace(n, MakeScene(n)).first;
  return it->second;
}

ContactFeaturesParams BenchParams() {
  ContactFeaturesParams p;
  p.threshold_pa = kThresholdPa;
  p.noise_frames = 0;
  p.hysteresis_ratio = 1;
  p.connectivity = 8;
  p.fit_orientation = false;  // the moments' orientation, as cv::moments gives it
  return p;
}

/// The OpenCV way. Buffers persist across frames, as a careful user would keep them.
class OpenCvFeatures {
 public:
  void Compute(const TaxelGrid& grid, ContactSet& out) {
    const cv::Mat src(grid.rows, grid.cols, CV_32F, const_cast<float*>(grid.values.data()));
    cv::threshold(src, mask32_, kThresholdPa, 1.0, cv::THRESH_BINARY);
    mask32_.convertTo(mask8_, CV_8U);
    const int n = cv::connectedComponentsWithStats(mask8_, labels_, stats_, centroids_, 8, CV_32S);
    const double pitch = grid.pitch_m;
    const double area = pitch * pitch;
    found_.clear();
    for (int i = 1; i < n; ++i) {
      const cv::Rect roi(stats_.at<int>(i, cv::CC_STAT_LEFT), stats_.at<int>(i, cv::CC_STAT_TOP),
                         stats_.at<int>(i, cv::CC_STAT_WIDTH),
                         stats_.at<int>(i, cv::CC_STAT_HEIGHT));
      cv::compare(labels_(roi), i, component_, cv::CMP_EQ);
      weights_.create(roi.size(), CV_32F);
      weights_.setTo(0);
      src(roi).copyTo(weights_, component_);
      const cv::Moments m = cv::moments(weights_, false);
      double peak = 0;
      cv::minMaxLoc(src(roi), nullptr, &peak, nullptr, nullptr, component_);
      ContactSet::Contact c;
      c.x_m = (roi.x + m.m10 / m.m00) * pitch;
      c.y_m = (roi.y + m.m01 / m.m00) * pitch;
      c.force_n = m.m00 * area;
      const double mu20 = m.mu20 / m.m00, mu11 = m.mu11 / m.m00, mu02 = m.mu02 / m.m00;
      double orientation = 0.5 * std::atan2(2 * mu11, mu20 - mu02);
      if (orientation <= -M_PI / 2) orientation += M_PI;
      c.orientation_rad = orientation;
      const double half_trace = 0.5 * (mu20 + mu02), half_diff = 0.5 * (mu20 - mu02);
      const double root = std::sqrt(half_diff * half_diff + mu11 * mu11);
      const double major = half_trace + root, minor = std::max(0.0, half_trace - root);
      c.eccentricity = major > 0 ? std::sqrt(std::max(0.0, 1 - minor / major)) : 0.0;
      c.taxels = stats_.at<int>(i, cv::CC_STAT_AREA);
      c.area_m2 = c.taxels * area;
      c.peak_pressure_pa = peak;
      found_.push_back(c);
    }
    std::sort(found_.begin(), found_.end(),
              [](const auto& a, const auto& b) { return a.force_n > b.force_n; });
    out.count = std::min(static_cast<int>(found_.size()), ContactSet::kMaxContacts);
    for (int i = 0; i < out.count; ++i) {
      out.contacts[static_cast<std::size_t>(i)] = found_[static_cast<std::size_t>(i)];
    }
  }

 private:
  cv::Mat mask32_, mask8_, labels_, stats_, centroids_, component_, weights_;
  std::vector<ContactSet::Contact> found_;
};

bool Close(double a, double b, double rel = 1e-6) {
  return std::fabs(a - b) <= rel * std::max({std::fabs(a), std::fabs(b), 1e-9});
}
bool CloseAngle(double a, double b) {
  double d = std::fmod(std::fabs(a - b), M_PI);
  return std::min(d, M_PI - d) <= 1e-6;
}

/// Every frame of every size: the same contacts both ways. Prints the first difference.
bool ResultsAgree() {
  for (const int n : kSizes) {
    const Scene& scene = SceneOf(n);
    ContactFeatureExtractor vtp(BenchParams(), n * n);
    OpenCvFeatures cv;
    ContactSet a, b;
    ContactEventBuffer events;
    int contacts = 0;
    for (int k = 0; k < kFrames; ++k) {
      vtp.Update(scene.Grid(k), 0, a, events);
      cv.Compute(scene.Grid(k), b);
      if (a.count != b.count || a.count == 0) {
        std::fprintf(stderr, "%dx%d frame %d: vtp %d contacts, OpenCV %d\n", n, n, k, a.count,
                     b.count);
        return false;
      }
      for (int i = 0; i < a.count; ++i) {
        const ContactSet::Contact& x = a.contacts[static_cast<std::size_t>(i)];
        const ContactSet::Contact& y = b.contacts[static_cast<std::size_t>(i)];
        if (!Close(x.x_m, y.x_m) || !Close(x.y_m, y.y_m) || !Close(x.force_n, y.force_n) ||
            !CloseAngle(x.orientation_rad, y.orientation_rad) ||
            !Close(x.eccentricity, y.eccentricity) || x.taxels != y.taxels ||
            !Close(x.area_m2, y.area_m2) || !Close(x.peak_pressure_pa, y.peak_pressure_pa)) {
          std::fprintf(stderr,
                       "%dx%d frame %d contact %d differs: vtp (%.9g, %.9g) %.9g N %.9g rad "
                       "e %.9g; OpenCV (%.9g, %.9g) %.9g N %.9g rad e %.9g\n",
                       n, n, k, i, x.x_m, x.y_m, x.force_n, x.orientation_rad, x.eccentricity,
                       y.x_m, y.y_m, y.force_n, y.orientation_rad, y.eccentricity);
          return false;
        }
      }
      contacts += a.count;
    }
    std::printf("%2dx%-2d: %d frames, %d contacts, vtp and OpenCV agree (1e-6)\n", n, n, kFrames,
                contacts);
  }
  return true;
}

/// range(1): 1 to fit every contact's orientation (FitHertzEllipse), not only moments.
void BM_FeaturesVtp(benchmark::State& state) {
  const Scene& scene = SceneOf(static_cast<int>(state.range(0)));
  ContactFeaturesParams params = BenchParams();
  params.fit_orientation = state.range(1) != 0;
  params.fit_min_eccentricity = 0;
  ContactFeatureExtractor x(params, scene.n * scene.n);
  ContactSet set;
  ContactEventBuffer events;
  int k = 0;
  for (auto _ : state) {
    x.Update(scene.Grid(k), 0, set, events);
    benchmark::DoNotOptimize(set);
    k = k + 1 == kFrames ? 0 : k + 1;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_FeaturesOpenCv(benchmark::State& state) {
  const Scene& scene = SceneOf(static_cast<int>(state.range(0)));
  OpenCvFeatures cv;
  ContactSet set;
  int k = 0;
  for (auto _ : state) {
    cv.Compute(scene.Grid(k), set);
    benchmark::DoNotOptimize(set);
    k = k + 1 == kFrames ? 0 : k + 1;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_ShearSlip(benchmark::State& state) {
  const Scene& scene = SceneOf(static_cast<int>(state.range(0)));
  ContactFeatureExtractor x(BenchParams(), scene.n * scene.n);
  std::vector<ContactSet> sets(kFrames);
  ContactEventBuffer feature_events;
  for (int k = 0; k < kFrames; ++k) {
    x.Update(scene.Grid(k), 0, sets[static_cast<std::size_t>(k)], feature_events);
  }
  ShearSlipTracker tracker({});
  ContactSet out;
  ShearSlipEventBuffer events;
  std::int64_t frame = 0;
  for (auto _ : state) {
    const std::int64_t t_ns = frame * 1'000'000'000 / static_cast<std::int64_t>(kRateHz);
    tracker.Update(sets[static_cast<std::size_t>(frame % kFrames)], t_ns, out, events);
    benchmark::DoNotOptimize(out);
    ++frame;
  }
  state.SetItemsProcessed(state.iterations());
}

// ---- calibration ----------------------------------------------------------------------
// Raw frames are the scene's pressures turned into counts through a known gain and offset
// (`counts = offset + p / gain`); the calibrator turns them back. No tare (the offsets
// are the baseline), drift tracking on, and with or without a 4-neighbour crosstalk
// solve (CHOLMOD factor made once, solved per frame).

constexpr double kGainPaPerCount = 10;
constexpr double kOffsetCounts = 100;
constexpr double kCouplingRatio = 0.03;

std::vector<std::vector<float>> RawFrames(const Scene& scene) {
  std::vector<std::vector<float>> raw;
  for (const std::vector<float>& f : scene.frames) {
    std::vector<float> counts(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) {
      counts[i] = static_cast<float>(kOffsetCounts + f[i] / kGainPaPerCount);
    }
    raw.push_back(std::move(counts));
  }
  return raw;
}

/// `pwl_points` > 0: with a shared saturation curve of that many breakpoints, the form
/// `vtpipe calibrate` writes (p_sat 50 kPa, loads up to 50 kPa).
TaxelCalibrator MakeCalibrator(int n, bool crosstalk, int pwl_points = 0) {
  CalibrationData data = IdentityCalibration(n, n);
  data.gain_pa_per_count.assign(static_cast<std::size_t>(n * n), kGainPaPerCount);
  data.offset_counts.assign(static_cast<std::size_t>(n * n), kOffsetCounts);
  if (crosstalk) data.crosstalk_ratio = kCouplingRatio;
  if (pwl_points > 0)
    data.pwl.emplace_back(SaturationInverseCurve(50e3, -2.5e3, 100e3, pwl_points));
  TaxelCalibratorOptions options;
  options.tare_frames = 0;
  options.detect_stuck = false;
  return TaxelCalibrator(data, options);
}

/// range(0): side; range(1): 1 with crosstalk; range(2): 1 to run ContactFeatures too;
/// range(3): breakpoints of a shared saturation curve (0: none).
void BM_Calibration(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scene& scene = SceneOf(n);
  const std::vector<std::vector<float>> raw = RawFrames(scene);
  TaxelCalibrator calibrator =
      MakeCalibrator(n, state.range(1) != 0, static_cast<int>(state.range(3)));
  const bool features = state.range(2) != 0;
  ContactFeatureExtractor extractor(BenchParams(), n * n);
  std::vector<float> pressure(static_cast<std::size_t>(n * n));
  ContactSet set;
  ContactEventBuffer events;
  int k = 0;
  for (auto _ : state) {
    const CalibrationStatus status =
        calibrator.Calibrate(raw[static_cast<std::size_t>(k)], 1.0 / kRateHz, pressure);
    if (status != CalibrationStatus::kCalibrated) {
      state.SkipWithError("calibrator did not calibrate");
      break;
    }
    if (features) extractor.Update({n, n, kPitch, pressure}, 0, set, events);
    benchmark::DoNotOptimize(pressure.data());
    benchmark::DoNotOptimize(set);
    k = k + 1 == kFrames ? 0 : k + 1;
  }
  state.SetItemsProcessed(state.iterations());
}

/// The crosstalk solve alone (CrosstalkSolver::Solve on the calibrated frames' pressures,
/// the same 4-neighbour coupling): the part of calib+xtalk the factor's substitutions take.
void BM_CrosstalkSolve(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Scene& scene = SceneOf(n);
  CrosstalkSolver solver(CouplingMatrix::Neighbour(n, n, kCouplingRatio));
  std::vector<float> out(static_cast<std::size_t>(n * n));
  int k = 0;
  for (auto _ : state) {
    solver.Solve(scene.frames[static_cast<std::size_t>(k)], out);
    benchmark::DoNotOptimize(out.data());
    k = k + 1 == kFrames ? 0 : k + 1;
  }
  state.SetItemsProcessed(state.iterations());
}

/// Console output as usual, plus each run's time per frame for the table.
class CapturingReporter : public benchmark::ConsoleReporter {
 public:
  explicit CapturingReporter(OutputOptions options) : ConsoleReporter(options) {}
  void ReportRuns(const std::vector<Run>& reports) override {
    for (const Run& run : reports) {
      if (run.error_occurred) continue;
      const std::string name = run.run_name.str();
      if (run.run_type == Run::RT_Iteration && !medians_.count(name)) {
        ns_[name] = run.GetAdjustedCPUTime();
      } else if (run.aggregate_name == "median") {
        medians_[name] = true;
        ns_[name] = run.GetAdjustedCPUTime();
      }
    }
    ConsoleReporter::ReportRuns(reports);
  }
  double Ns(const std::string& name) const {
    const auto it = ns_.find(name);
    return it == ns_.end() ? 0 : it->second;
  }

 private:
  std::map<std::string, double> ns_;
  std::map<std::string, bool> medians_;
};

void PrintTable(const CapturingReporter& reporter) {
  std::printf("\nCPU ns per frame (median of repetitions if any); OpenCV/vtp > 1: vtp is faster\n");
  std::printf("%-8s %14s %14s %14s %12s %16s\n", "size", "vtp features", "OpenCV", "OpenCV/vtp",
              "ShearSlip", "vtp + angle fit");
  for (const int n : kSizes) {
    const std::string arg = "/" + std::to_string(n);
    const double vtp = reporter.Ns("Features/vtp" + arg + "/0");
    const double cv = reporter.Ns("Features/OpenCV" + arg);
    std::printf("%2dx%-5d %14.1f %14.1f %14.2f %12.1f %16.1f\n", n, n, vtp, cv,
                vtp > 0 ? cv / vtp : 0, reporter.Ns("ShearSlip" + arg),
                reporter.Ns("Features/vtp" + arg + "/1"));
  }
  std::printf(
      "\nCPU ns per frame: calibration, and calibration + features (goal for 16x16: "
      "1000 without crosstalk, 3000 with)\n");
  std::printf("%-8s %12s %12s %14s %14s %12s %12s %12s\n", "size", "calib", "calib+xtalk",
              "calib+feat", "calib+xt+feat", "xtalk solve", "calib+pwl41", "calib+pwl161");
  for (const int n : kSizes) {
    const std::string arg = "/" + std::to_string(n);
    std::printf(
        "%2dx%-5d %12.1f %12.1f %14.1f %14.1f %12.1f %12.1f %12.1f\n", n, n,
        reporter.Ns("Calibration" + arg + "/0/0/0"), reporter.Ns("Calibration" + arg + "/1/0/0"),
        reporter.Ns("Calibration" + arg + "/0/1/0"), reporter.Ns("Calibration" + arg + "/1/1/0"),
        reporter.Ns("CrosstalkSolve" + arg), reporter.Ns("Calibration" + arg + "/0/0/41"),
        reporter.Ns("Calibration" + arg + "/0/0/161"));
  }
}

}  // namespace
}  // namespace vtp

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  if (!vtp::ResultsAgree()) return 1;
  for (const int n : vtp::kSizes) {
    benchmark::RegisterBenchmark("Features/vtp", &vtp::BM_FeaturesVtp)->Args({n, 0});
    benchmark::RegisterBenchmark("Features/vtp", &vtp::BM_FeaturesVtp)->Args({n, 1});
    benchmark::RegisterBenchmark("Features/OpenCV", &vtp::BM_FeaturesOpenCv)->Arg(n);
  }
  for (const int n : vtp::kSizes) {
    benchmark::RegisterBenchmark("ShearSlip", &vtp::BM_ShearSlip)->Arg(n);
  }
  for (const int n : vtp::kSizes) {
    for (const int crosstalk : {0, 1}) {
      for (const int features : {0, 1}) {
        benchmark::RegisterBenchmark("Calibration", &vtp::BM_Calibration)
            ->Args({n, crosstalk, features, 0});
      }
    }
    for (const int points : {41, 161}) {
      benchmark::RegisterBenchmark("Calibration", &vtp::BM_Calibration)->Args({n, 0, 0, points});
    }
    benchmark::RegisterBenchmark("CrosstalkSolve", &vtp::BM_CrosstalkSolve)->Arg(n);
  }
  const bool color = isatty(fileno(stdout)) != 0;
  vtp::CapturingReporter reporter(color ? benchmark::ConsoleReporter::OO_ColorTabular
                                        : benchmark::ConsoleReporter::OO_Tabular);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  vtp::PrintTable(reporter);
  benchmark::Shutdown();
  return 0;
}
