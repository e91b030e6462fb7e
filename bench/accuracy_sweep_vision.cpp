/// @file
/// accuracy_sweep_vision: the vision part of the accuracy sweep
/// (docs/accuracy.md), against CameraSim's truth, with the camera
/// rendering through other intrinsics than the calibration the pipeline is given
/// (tests/testing/vision_accuracy_sweep.h: focal +1 %, principal point (+2, −2) px,
/// k1 + 0.01). Prints, per distance (0.2–1.5 m) and tilt (0–70°):
///   - marker translation error as % of distance (median, p95, worst), detections, and
///     the signed range error; the same grid with the calibration right (the estimator's
///     own error); each error source alone at three distances (which one bounds it);
///   - SSD tracking error in px (median, p95, worst), with the mis-calibrated camera.
/// Goals: marker ≤ 1 % of distance, SSD ≤ 0.1 px (95th percentile per condition).
///   accuracy_sweep_vision [--frames=N] [--ssd_frames=N] [--quick] [--only=marker|ssd]
/// --quick: three distances and three tilts (a minute); the full grid takes ~10 min on
/// one core. Not a timing benchmark: every figure is an error against the truth.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "tests/testing/vision_accuracy_sweep.h"

namespace vtp {
namespace {

using testing::ErrorStats;
using testing::MarkerConditionResult;
using testing::SsdConditionResult;
using testing::VisionCondition;

constexpr double kDeg = M_PI / 180;

struct Options {
  int frames = 10;
  int ssd_frames = 30;
  bool quick = false;
  bool marker = true, ssd = true;  ///< --only=marker | --only=ssd
};

Options Parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--frames=", 0) == 0) {
      o.frames = std::atoi(a.c_str() + 9);
    } else if (a.rfind("--ssd_frames=", 0) == 0) {
      o.ssd_frames = std::atoi(a.c_str() + 13);
    } else if (a == "--only=marker") {
      o.ssd = false;
    } else if (a == "--only=ssd") {
      o.marker = false;
    } else if (a == "--quick") {
      o.quick = true;
    } else {
      std::fprintf(stderr, "accuracy_sweep_vision: unknown argument '%s'\n", a.c_str());
      std::exit(2);
    }
  }
  if (o.frames < 1 || o.ssd_frames < 1) {
    std::fprintf(stderr, "accuracy_sweep_vision: --frames and --ssd_frames must be >= 1\n");
    std::exit(2);
  }
  return o;
}

struct Worst {
  double p95 = 0;
  std::string where;
  int met = 0, conditions = 0, missed_detections = 0;
  void Add(double value, double goal, const VisionCondition& c) {
    ++conditions;
    met += value <= goal;
    if (value > p95) {
      p95 = value;
      char buf[64];
      std::snprintf(buf, sizeof buf, "d %.2f m, tilt %.0f deg", c.distance_m, c.tilt_rad / kDeg);
      where = buf;
    }
  }
};

void MarkerTable(const char* title, const std::vector<double>& distances,
                 const std::vector<double>& tilts, const CameraMismatch& mismatch, int frames,
                 Worst& worst) {
  std::printf("\n%s\n", title);
  std::printf(
      "| d (m) | tilt | detected | translation %% of d: median | p95 | worst | "
      "range %% median | rotation median (deg) |\n|---|---|---|---|---|---|---|---|\n");
  for (const double d : distances) {
    for (const double tilt : tilts) {
      const VisionCondition c{d, tilt * kDeg, mismatch, frames};
      const MarkerConditionResult r = testing::RunMarkerCondition(c);
      const ErrorStats& t = r.translation_percent;
      std::printf("| %.2f | %.0f° | %d/%d | %.3f | %.3f | %.3f | %+.3f | %.2f |\n", d, tilt,
                  r.detected, r.frames, t.median, t.p95, t.worst, r.range_percent.median,
                  r.rotation_deg.median);
      std::fflush(stdout);
      if (r.detected > 0) worst.Add(t.p95, 1.0, c);
      worst.missed_detections += r.frames - r.detected;
    }
  }
}

}  // namespace
}  // namespace vtp

int main(int argc, char** argv) {
  using namespace vtp;
  const Options o = Parse(argc, argv);
  const std::vector<double> distances =
      o.quick ? std::vector<double>{0.2, 0.75, 1.5}
              : std::vector<double>{0.2, 0.3, 0.5, 0.75, 1.0, 1.25, 1.5};
  const std::vector<double> tilts =
      o.quick ? std::vector<double>{0, 45, 70} : std::vector<double>{0, 15, 30, 45, 60, 70};
  const CameraMismatch mismatch = testing::SweepMismatch();
  std::printf(
      "accuracy_sweep_vision: 1280x720, f 900 px, noise 2, 80 mm AprilTag 36h11; "
      "mismatch: focal %+.1f %%, principal point (%+.0f, %+.0f) px, k1 %+.3f; %d "
      "marker frames and %d SSD frames per condition\n",
      100 * mismatch.focal_error, mismatch.cx_error_px, mismatch.cy_error_px, mismatch.k1_error,
      o.frames, o.ssd_frames);

  Worst mis, cal;
  if (o.marker) {
    MarkerTable("## Marker, mis-calibrated camera (goal: p95 <= 1 % of distance)", distances, tilts,
                mismatch, o.frames, mis);
    MarkerTable("## Marker, calibration right (the estimator's own error)", distances, tilts,
                CameraMismatch{}, o.frames, cal);

    std::printf("\n## Marker, each error source alone (tilt 30 deg)\n");
    std::printf(
        "| source | d (m) | translation %% of d: median | p95 | range %% median |\n"
        "|---|---|---|---|---|\n");
    for (int source = 0; source < 3; ++source) {
      CameraMismatch m;
      const char* name = source == 0   ? "focal +1 %"
                         : source == 1 ? "principal (+2, -2) px"
                                       : "k1 +0.01";
      if (source == 0) m.focal_error = mismatch.focal_error;
      if (source == 1) m.cx_error_px = mismatch.cx_error_px, m.cy_error_px = mismatch.cy_error_px;
      if (source == 2) m.k1_error = mismatch.k1_error;
      for (const double d : {0.2, 0.75, 1.5}) {
        const testing::MarkerConditionResult r =
            testing::RunMarkerCondition(VisionCondition{d, 30 * kDeg, m, o.frames});
        std::printf("| %s | %.2f | %.3f | %.3f | %+.3f |\n", name, d, r.translation_percent.median,
                    r.translation_percent.p95, r.range_percent.median);
        std::fflush(stdout);
      }
    }
  }

  Worst ssd;
  int lost = 0;
  if (o.ssd) {
    std::printf("\n## SSD (homography warp), mis-calibrated camera (goal: p95 <= 0.1 px)\n");
    std::printf(
        "| d (m) | tilt | template (px) | converged | error median (px) | p95 | worst |\n"
        "|---|---|---|---|---|---|---|\n");
    for (const double d : distances) {
      for (const double tilt : tilts) {
        const VisionCondition c{d, tilt * kDeg, mismatch, o.ssd_frames};
        const SsdConditionResult r = testing::RunSsdCondition(c);
        std::printf("| %.2f | %.0f° | %d | %d/%d | %.3f | %.3f | %.3f |\n", d, tilt, r.template_px,
                    r.converged, r.frames, r.error_px.median, r.error_px.p95, r.error_px.worst);
        std::fflush(stdout);
        ssd.Add(r.error_px.p95, 0.1, c);
        lost += r.frames - r.converged;
      }
    }
  }

  std::printf("\n## Summary\n");
  std::printf(
      "marker, mis-calibrated: p95 <= 1 %% of d in %d of %d conditions (worst p95 %.3f %% "
      "at %s), %d frames without a pose\n",
      mis.met, mis.conditions, mis.p95, mis.where.c_str(), mis.missed_detections);
  std::printf(
      "marker, calibrated: p95 <= 1 %% of d in %d of %d conditions (worst p95 %.3f %% at "
      "%s), %d frames without a pose\n",
      cal.met, cal.conditions, cal.p95, cal.where.c_str(), cal.missed_detections);
  std::printf(
      "ssd, mis-calibrated: p95 <= 0.1 px in %d of %d conditions (worst p95 %.3f px at "
      "%s), %d frames not converged\n",
      ssd.met, ssd.conditions, ssd.p95, ssd.where.c_str(), lost);
  return 0;
}
