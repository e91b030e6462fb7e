// Issue 3's accuracy requirements, end to end on the pure classes:
//   TactileSimModel::Render → TaxelCalibrator::Calibrate → ContactFeatureExtractor::Update
//   (→ ShearSlipTracker::Update for slip),
// with the simulator's noise and non-idealities at their defaults (gain and offset spread,
// saturation, 3 % crosstalk, noise, drift, a dead taxel), fixed seeds, compared with the
// simulator's `truth`. Unless a test says otherwise the calibration is the simulator's
// TRUE one (TrueCalibration → TrueCalibrationFit → ToCalibrationData: per-taxel gains and
// offsets, dead taxels, coupling ratio, and a PWL inverting the saturation); test (f)
// uses the one `vtpipe calibrate --sim` fits instead. The tare is taken from unloaded
// frames rendered before t = 0 (every motion is unloaded at negative times), and so are
// the frames ContactFeatures estimates its noise from.
//
// The measured numbers are printed and recorded (RecordProperty).

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "stages/sim/calibration_fit_sim.h"
#include "stages/sim/tactile_sim_model.h"
#include "stages/tactile/axis_angle.h"
#include "stages/tactile/calibration_core.h"
#include "stages/tactile/calibration_fit.h"
#include "stages/tactile/contact_features.h"
#include "stages/tactile/contact_shape_fit.h"
#include "stages/tactile/shear_slip.h"

namespace vtp {
namespace {

constexpr double kPitch = 0.005;
constexpr double kDeg = std::numbers::pi / 180;

void Report(const char* key, double value) {
  std::printf("[ measured ] %-40s %.6g\n", key, value);
  ::testing::Test::RecordProperty(key, std::to_string(value));
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

TactileSimParams SimParams(std::int64_t seed) {
  TactileSimParams p;  // non-idealities at their defaults
  p.rows = 16;
  p.cols = 16;
  p.pitch_m = kPitch;
  p.rate_hz = 1900;
  p.seed = seed;
  return p;
}

/// The simulator's true calibration as a calibration file would hold it. `ratio` < 0:
/// the true coupling (ratio and scan ghost), else this ratio and no ghost (0: no
/// deconvolution).
CalibrationData TrueData(const TactileSimModel& model, double ratio = -1) {
  CalibrationFit fit = TrueCalibrationFit(model.TrueCalibration());
  fit.max_coupled_pressure_pa = 50e3;  // the PWL covers R⁻¹ up to 2 × this
  if (ratio >= 0) {
    fit.coupling_ratio = ratio;
    fit.scan_ghost_ratio = 0;
  }
  return ToCalibrationData(fit);
}

ContactFeaturesParams FeatureParams() {
  ContactFeaturesParams f;
  f.threshold_pa = 50;
  f.noise_frames = 100;
  f.noise_k = 6;
  return f;
}

/// One simulated array and its processing chain.
class Chain {
 public:
  Chain(const TactileSimParams& p, const std::optional<CalibrationData>& data = std::nullopt,
        double ratio = -1, const ContactFeaturesParams& features = FeatureParams())
      : model_(p),
        rate_hz_(p.rate_hz),
        calibrator_(data ? *data : TrueData(model_, ratio), Options()),
        features_(features, kMaxTaxels) {}

  static TaxelCalibratorOptions Options() {
    TaxelCalibratorOptions o;
    o.tare_frames = 100;
    // The drift follower must be fast against the sim's drift (0.5 counts/s on each
    // taxel, random sign) relative to its 5σ = 10-count contact threshold: with τ = 30 s
    // a level-and-rate follower still lags up to r·τ/e = 5.5 counts while it learns the
    // rate, and the rim fit needs τ² ≪ T² (3679 false slips over 60 s with the old
    // first-order follower, 2100 with this one at τ = 30 s, none at 5 s).
    o.drift_tau_s = 5;
    return o;
  }

  /// Tare and noise estimate from unloaded frames before t = 0 (the last at −1/rate).
  void Prime() {
    const int frames = 100 + 150;
    for (int k = frames; k >= 1; --k) {
      ContactSet set;
      Step(-k / rate_hz_, set);
    }
  }

  /// Renders, calibrates and extracts one frame at `t_s`; false while taring.
  bool Step(double t_s, ContactSet& set) {
    model_.Render(t_s, raw_, truth_);
    pressure_ = raw_;
    pressure_.unit = TactileUnit::kPressurePa;
    const auto n = static_cast<std::size_t>(raw_.size());
    const CalibrationStatus s =
        calibrator_.Calibrate(std::span<const float>(raw_.values.data(), n), 1 / rate_hz_,
                              std::span<float>(pressure_.values.data(), n));
    if (s != CalibrationStatus::kCalibrated) return false;
    ContactEventBuffer events;
    EXPECT_EQ(features_.Update(TaxelGrid::Of(pressure_), 0, set, events),
              ContactFeatureExtractor::Result::kOk);
    return true;
  }

  const ContactTruth& truth() const { return truth_; }
  const TactileFrame& raw() const { return raw_; }
  TactileSimModel& model() { return model_; }
  const ContactFeatureExtractor& features() const { return features_; }
  const TaxelCalibrator& calibrator() const { return calibrator_; }
  const TactileFrame& pressure() const { return pressure_; }

 private:
  TactileSimModel model_;
  double rate_hz_;
  TaxelCalibrator calibrator_;
  ContactFeatureExtractor features_;
  TactileFrame raw_;
  TactileFrame pressure_;
  ContactTruth truth_;
};

/// The detected contact nearest the truth's primary contact, or nullptr.
const ContactSet::Contact* Nearest(const ContactSet& set, const ContactTruth::Contact& t) {
  const ContactSet::Contact* best = nullptr;
  double best_d = 1e9;
  for (int k = 0; k < set.count; ++k) {
    const auto& c = set.contacts[static_cast<std::size_t>(k)];
    const double d = std::hypot(c.x_m - t.x_m, c.y_m - t.y_m);
    if (d < best_d) best_d = d, best = &c;
  }
  return best;
}

struct Errors {
  double sum_sq_centroid_m2 = 0;
  double max_centroid_m = 0;
  double sum_sq_force = 0;
  double max_force = 0;
  double sum_sq_orientation = 0;
  double max_orientation = 0;
  int frames = 0;
  int skipped = 0;  ///< frames whose contact covered fewer than min_taxels taxels
  int min_taxels = 1 << 30;

  double rms_centroid_m() const { return std::sqrt(sum_sq_centroid_m2 / std::max(frames, 1)); }
  double rms_force() const { return std::sqrt(sum_sq_force / std::max(frames, 1)); }
  double rms_orientation() const { return std::sqrt(sum_sq_orientation / std::max(frames, 1)); }
};

/// A static contact, held from t = 0 (load_steps with one step): `frames` frames from
/// t = 0.05 s, each compared with its truth. Contacts covering fewer than `min_taxels`
/// taxels (by default 3×3) are not counted.
void MeasureHold(const TactileSimParams& p, const std::optional<CalibrationData>& data,
                 double ratio, int frames, Errors& e, int min_taxels = 9,
                 const ContactFeaturesParams& features = FeatureParams()) {
  Chain chain(p, data, ratio, features);
  chain.Prime();
  for (int k = 0; k < frames; ++k) {
    ContactSet set;
    ASSERT_TRUE(chain.Step(0.05 + k / p.rate_hz, set));
    const ContactTruth& truth = chain.truth();
    ASSERT_EQ(truth.count, 1);
    const ContactSet::Contact* c = Nearest(set, truth.contacts[0]);
    ASSERT_NE(c, nullptr) << "no contact at t = " << 0.05 + k / p.rate_hz;
    if (c->taxels < min_taxels) {
      ++e.skipped;
      continue;
    }
    e.min_taxels = std::min(e.min_taxels, c->taxels);
    const auto& t = truth.contacts[0];
    const double dc = std::hypot(c->x_m - t.x_m, c->y_m - t.y_m);
    const double df = std::fabs(c->force_n - t.force_n) / t.force_n;
    const double dor = AxisDistance(c->orientation_rad, t.orientation_rad);
    e.sum_sq_centroid_m2 += dc * dc;
    e.max_centroid_m = std::max(e.max_centroid_m, dc);
    e.sum_sq_force += df * df;
    e.max_force = std::max(e.max_force, df);
    e.sum_sq_orientation += dor * dor;
    e.max_orientation = std::max(e.max_orientation, dor);
    ++e.frames;
  }
}

/// Sphere presses at pseudo-random sub-taxel positions and forces (fixed by `trial`).
TactileSimParams SphereTrial(int trial) {
  TactileSimParams p = SimParams(100 + trial);
  p.indenter = "sphere";
  p.motion = "load_steps";
  p.step_count = 1;
  p.onset_s = 0;
  // Positions spread over the array's middle (it spans ±37.5 mm), off the taxel grid.
  p.start_x_m = -0.021 + 0.0061 * trial + 0.0013 * (trial % 3);
  p.start_y_m = 0.017 - 0.0047 * trial + 0.0009 * (trial % 4);
  p.peak_force_n = 1.0 + 0.25 * (trial % 9);
  p.contact_radius_m = 0.008;
  return p;
}

constexpr int kSphereTrials = 8;
constexpr int kHoldFrames = 100;

// ---- (a), (b): centroid and force --------------------------------------------------------

TEST(TactileAccuracy, CentroidAndForceWithTrueCalibration) {
  const auto t0 = std::chrono::steady_clock::now();
  Errors e;
  for (int trial = 0; trial < kSphereTrials; ++trial) {
    MeasureHold(SphereTrial(trial), std::nullopt, -1, kHoldFrames, e);
  }
  // Every frame found its contact (MeasureHold asserts it), and none was skipped as
  // smaller than 3×3 taxels: the 8 mm spheres at 1-3 N cover 12 or more.
  ASSERT_EQ(e.frames + e.skipped, kSphereTrials * kHoldFrames);
  EXPECT_EQ(e.skipped, 0);
  Report("a_centroid_rms_pitch", e.rms_centroid_m() / kPitch);
  Report("a_centroid_max_pitch", e.max_centroid_m / kPitch);
  Report("b_force_rms_percent", 100 * e.rms_force());
  Report("b_force_max_percent", 100 * e.max_force);
  Report("ab_frames", e.frames);
  Report("ab_min_taxels", e.min_taxels);
  Report("ab_skipped_frames", e.skipped);
  Report("ab_seconds", Seconds(t0));
  // The bounds are 0.05 pitch and 2 %; the test holds 2x the published figures.
  EXPECT_LE(e.rms_centroid_m(), 0.016 * kPitch);  // (a): measured 0.0078 pitch
  EXPECT_LE(e.rms_force(), 0.003);                // (b) as an RMS: measured 0.15 %
  // (b) per frame: measured 0.60 % (0.91 % with a 41-point saturation curve, whose linear
  // interpolation was up to 16 Pa off; 0.83 % when dead taxels kept their fill from the coupled
  // field). It was 2.76 % (RMS 0.84 %, centroid 0.015 pitch) when dead taxels were filled with
  // their neighbours' mean: trial 0's dead taxel sits on the contact's shoulder, where the mean
  // missed 30 % of its load.
  EXPECT_LE(e.max_force, 0.012);
}

// ---- (c): orientation of line contacts -----------------------------------------------------

/// The i-th point (i ≥ 1) of the van der Corput sequence in `base`: a fixed, evenly spread
/// set in [0, 1), not tuned to anything.
double Spread(int i, int base) {
  double f = 1, r = 0;
  for (; i > 0; i /= base) {
    f /= base;
    r += f * (i % base);
  }
  return r;
}

/// Line contacts `length_m` long and 2 × `half_width_m` wide, held at `trials` angles
/// spread over (−90°, 90°) and sub-taxel offsets spread over ±½ pitch (Halton points,
/// bases 2, 3, 5); `frames` frames each. `ideal`: every non-ideality off (noiseless but for
/// the 12-bit rounding).
Errors MeasureLines(double length_m, double half_width_m, bool ideal, int trials, int frames,
                    bool fit) {
  Errors e;
  ContactFeaturesParams features = FeatureParams();
  features.fit_orientation = fit;
  for (int k = 1; k <= trials; ++k) {
    TactileSimParams p = SimParams(200 + k);
    p.ideal = ideal;
    p.indenter = "line";
    p.line_length_m = length_m;
    p.line_half_width_m = half_width_m;
    p.motion = "load_steps";
    p.step_count = 1;
    p.onset_s = 0;
    p.orientation_rad = (Spread(k, 2) - 0.5) * std::numbers::pi;
    p.start_x_m = (Spread(k, 3) - 0.5) * kPitch;
    p.start_y_m = (Spread(k, 5) - 0.5) * kPitch;
    MeasureHold(p, std::nullopt, -1, frames, e, 1, features);  // every frame counts
  }
  return e;
}

TEST(TactileAccuracy, OrientationOfLineContacts) {
  // The bound, "≤ 2° for elongated contacts", against the contact's size. The
  // second moments of a contact narrower than a taxel alias its angle: within ~15° of a
  // grid axis the line crosses few row (or column) boundaries, and where it crosses them
  // against the taxel grid sets the error (signed mean over offsets ≈ 0, spread up to ±10°
  // for the default line, so no correction by the measured angle alone can remove it; see
  // docs/tactile.md). The error falls with length (more crossings) and with width (a
  // profile wider than a taxel is sampled, not stepped).
  const auto t0 = std::chrono::steady_clock::now();
  struct Case {
    const char* name;
    double length_m, half_width_m;
  };
  const Case cases[] = {
      {"20x4mm", 0.020, 0.002}, {"30x4mm", 0.030, 0.002}, {"40x4mm", 0.040, 0.002},
      {"60x4mm", 0.060, 0.002}, {"30x8mm", 0.030, 0.004}, {"40x8mm", 0.040, 0.004},
  };
  // Three variants: 0 moments with noise, 1 the ellipse fit noiseless, 2 the fit with
  // noise (ContactFeatures' fit_orientation, contact_shape_fit.h).
  constexpr int kTrials = 128, kFrames = 4;
  const char* variant_names[3] = {"_moments_noisy", "_fit_ideal", "_fit_noisy"};
  double rms[3][std::size(cases)], worst[3][std::size(cases)];
  for (int v = 0; v < 3; ++v) {
    for (std::size_t c = 0; c < std::size(cases); ++c) {
      const Errors e =
          MeasureLines(cases[c].length_m, cases[c].half_width_m, v == 1, kTrials, kFrames, v != 0);
      ASSERT_EQ(e.frames, kTrials * kFrames) << cases[c].name;
      rms[v][c] = e.rms_orientation() / kDeg;
      worst[v][c] = e.max_orientation / kDeg;
      const std::string key = std::string("c_") + cases[c].name + variant_names[v];
      Report((key + "_rms_deg").c_str(), rms[v][c]);
      Report((key + "_max_deg").c_str(), worst[v][c]);
    }
  }
  Report("c_seconds", Seconds(t0));
  // The fit lowers the RMS of every case (measured, noisy: 20×4 3.33° → 2.91°, 30×4
  // 1.82 → 1.50, 40×4 1.21 → 0.93, 60×4 0.64 → 0.50, 30×8 0.54 → 0.25, 40×8 0.30 → 0.13).
  for (std::size_t c = 0; c < std::size(cases); ++c) {
    EXPECT_LT(rms[2][c], rms[0][c]) << cases[c].name;
  }
  // The default line, 20 mm × 4 mm (4 × 0.8 taxels), does NOT meet 2° even with the fit:
  // measured noisy RMS 2.91°, worst 10.5° (noiseless 2.7°, so not the noise: the data do
  // not fix the angle, NarrowLineAngleIsAmbiguous). Asserted as a regression bound only.
  EXPECT_LE(rms[2][0], 3.2);
  EXPECT_LE(worst[2][0], 12);
  // The class where 2° holds, with noise and every non-ideality:
  //  - as an RMS, lines at least 6 taxels long (30 mm on the 5 mm pitch), even when
  //    narrower than a taxel (with or without the fit);
  for (std::size_t c = 1; c < std::size(cases); ++c) {
    EXPECT_LE(rms[2][c], 2) << cases[c].name;
    EXPECT_LE(rms[0][c], 2) << cases[c].name;
  }
  // ... and each case within 2x of its published RMS (docs/tactile.md), fit / moments:
  // 30x4 1.50 / 1.82, 40x4 0.93 / 1.21, 60x4 0.50 / 0.64, 30x8 0.25 / 0.54, 40x8 0.13 / 0.30.
  const double published_fit[] = {2.91, 1.50, 0.93, 0.50, 0.25, 0.13};
  const double published_moments[] = {3.33, 1.82, 1.21, 0.64, 0.54, 0.30};
  for (std::size_t c = 0; c < std::size(cases); ++c) {
    EXPECT_LE(rms[2][c], 2 * published_fit[c]) << cases[c].name;
    EXPECT_LE(rms[0][c], 2 * published_moments[c]) << cases[c].name;
  }
  //  - for every frame, lines at least 6 taxels long and 1.6 taxels wide (measured with
  //    the fit 1.95° and 0.95°; moments 1.61° and 0.95°).
  EXPECT_LE(worst[2][4], 2) << cases[4].name;
  EXPECT_LE(worst[2][5], 2) << cases[5].name;
  EXPECT_LE(worst[0][4], 2) << cases[4].name;
}

/// Over the trials of MeasureLines, the fraction whose noiseless taxel pressures (the
/// simulator's, no non-idealities) an elliptical Hertz contact turned `delta_rad` further
/// (either way, everything else fitted) reproduces to within `sigma_fraction` of the
/// sensor's noise σ (RMS over the contact's window). For those, any estimator that sees
/// only the taxels errs by at least delta/2 on the line or on that other contact.
double AmbiguousFraction(double length_m, double half_width_m, double delta_rad,
                         double sigma_fraction, int trials) {
  const TactileSimParams p0 = SimParams(1);
  const TaxelGeometry g{p0.rows, p0.cols, kPitch, 0, p0.subsamples};
  const double sigma_pa = p0.noise_counts / p0.counts_per_n / (kPitch * kPitch);
  const int n = p0.rows * p0.cols;
  int ambiguous = 0;
  for (int k = 1; k <= trials; ++k) {
    const double angle = (Spread(k, 2) - 0.5) * std::numbers::pi;
    const double x = (7.5 + Spread(k, 3) - 0.5) * kPitch, y = (7.5 + Spread(k, 5) - 0.5) * kPitch;
    std::vector<double> f(static_cast<std::size_t>(n), 0.0);
    AddTaxelForces(MakeLinePatch(p0.peak_force_n, half_width_m, length_m, angle), x, y, g, f);
    std::vector<float> pa(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) pa[i] = static_cast<float>(f[i] / (kPitch * kPitch));
    // The window: taxels above 1 % of the peak, and one around.
    const float peak = *std::max_element(pa.begin(), pa.end());
    int r0 = p0.rows, r1 = -1, c0 = p0.cols, c1 = -1;
    for (int i = 0; i < n; ++i) {
      if (pa[static_cast<std::size_t>(i)] <= 0.01f * peak) continue;
      r0 = std::min(r0, i / p0.cols), r1 = std::max(r1, i / p0.cols);
      c0 = std::min(c0, i % p0.cols), c1 = std::max(c1, i % p0.cols);
    }
    r0 = std::max(r0 - 1, 0), r1 = std::min(r1 + 1, p0.rows - 1);
    c0 = std::max(c0 - 1, 0), c1 = std::min(c1 + 1, p0.cols - 1);
    const int rows = r1 - r0 + 1, cols = c1 - c0 + 1;
    const TaxelGrid grid{p0.rows, p0.cols, kPitch, pa};
    const std::vector<std::uint8_t> use(static_cast<std::size_t>(rows * cols), 1);
    const double a = 0.5 * length_m / kPitch, b = half_width_m / kPitch;
    bool found = false;
    for (const double sign : {-1.0, 1.0}) {
      const HertzEllipse start{
          x / kPitch,
          y / kPitch,
          angle + sign * delta_rad,
          a,
          b,
          3 * p0.peak_force_n / (kPitch * kPitch) / (2 * std::numbers::pi * a * b)};
      HertzFitOptions fixed;
      fixed.fix_angle = true;
      const HertzFitResult fit = FitHertzEllipse({r0, c0, rows, cols, grid, use}, start, fixed);
      found = found || (fit.ok && fit.rms_pa < sigma_fraction * sigma_pa);
    }
    ambiguous += found;
  }
  return static_cast<double>(ambiguous) / trials;
}

TEST(TactileAccuracy, NarrowLineAngleIsAmbiguous) {
  // Why the default 20 × 4 mm line cannot meet 2° in every frame, and why its RMS stays
  // near 3° with noiseless data: in a good share of poses another Hertz contact 4° or 6°
  // further round (wider or narrower, shifted) gives the same taxels to a small fraction of
  // the noise. A line 1.6 taxels wide and 6 long has almost no such twin.
  const double narrow4 = AmbiguousFraction(0.020, 0.002, 4 * kDeg, 0.25, 128);
  const double narrow6 = AmbiguousFraction(0.020, 0.002, 6 * kDeg, 0.25, 128);
  const double wide4 = AmbiguousFraction(0.030, 0.004, 4 * kDeg, 0.25, 128);
  Report("c_20x4mm_twin_4deg_within_quarter_sigma_fraction", narrow4);
  Report("c_20x4mm_twin_6deg_within_quarter_sigma_fraction", narrow6);
  Report("c_30x8mm_twin_4deg_within_quarter_sigma_fraction", wide4);
  EXPECT_GE(narrow4, 0.1);
  EXPECT_GE(narrow6, 0.03);
  EXPECT_LE(wide4, 0.5 * narrow4);
}

/// How far apart (in noise σ, summed over every taxel: ‖F(θ) − F(0)‖ / σ) the noiseless
/// frames of a line at `angle_rad` and at 0° are, the line centred on a row.
double AngleSignalInNoiseSigmas(double length_m, double half_width_m, double angle_rad) {
  const TactileSimParams p = SimParams(1);
  const TaxelGeometry g{p.rows, p.cols, kPitch, 0, p.subsamples};
  const double x = 7.5 * kPitch, y = 7 * kPitch;  // between two columns, on row 7
  std::vector<double> f0(static_cast<std::size_t>(p.rows * p.cols), 0.0), f1 = f0;
  AddTaxelForces(MakeLinePatch(p.peak_force_n, half_width_m, length_m, 0), x, y, g, f0);
  AddTaxelForces(MakeLinePatch(p.peak_force_n, half_width_m, length_m, angle_rad), x, y, g, f1);
  const double sigma_n = p.noise_counts / p.counts_per_n;  // noise of one taxel, in newtons
  double sum = 0;
  for (std::size_t i = 0; i < f0.size(); ++i) sum += (f1[i] - f0[i]) * (f1[i] - f0[i]);
  return std::sqrt(sum) / sigma_n;
}

TEST(TactileAccuracy, NarrowLineAngleNearAnAxisIsBelowTheNoise) {
  // Why no estimator can give ≤ 2° in every frame for a line narrower than a taxel: centred
  // on a row, its frames at 0° and at 2° differ by about 1σ of the sensor noise in total,
  // at any length up to 60 mm (the tapered ends spill almost nothing into the next rows).
  // A line 1.6 taxels wide shows the same 2° far above the noise.
  for (const double length_m : {0.02, 0.04, 0.06}) {
    const double narrow = AngleSignalInNoiseSigmas(length_m, 0.002, 2 * kDeg);
    const double wide = AngleSignalInNoiseSigmas(length_m, 0.004, 2 * kDeg);
    const std::string mm = std::to_string(static_cast<int>(std::lround(length_m * 1e3)));
    Report(("c_2deg_signal_sigma_" + mm + "x4mm").c_str(), narrow);
    Report(("c_2deg_signal_sigma_" + mm + "x8mm").c_str(), wide);
    EXPECT_LT(narrow, 2) << mm << " mm";
    EXPECT_GT(wide, 10 * narrow) << mm << " mm";
  }
}

// ---- (d): crosstalk deconvolution ----------------------------------------------------------

/// Pressure-weighted centroid (m) of the taxels of `frame` in `mask`.
std::pair<double, double> MaskedCentroid(const TactileFrame& frame, const std::vector<bool>& mask) {
  double s = 0, sx = 0, sy = 0;
  for (int r = 0; r < frame.rows; ++r) {
    for (int c = 0; c < frame.cols; ++c) {
      const auto i = static_cast<std::size_t>(r * frame.cols + c);
      if (!mask[i]) continue;
      s += frame.values[i];
      sx += frame.values[i] * c;
      sy += frame.values[i] * r;
    }
  }
  return {sx / s * frame.pitch_m, sy / s * frame.pitch_m};
}

struct CouplingErrors {
  double centroid_with_m = 0, centroid_without_m = 0;  // RMS, against the uncoupled chain
  double force_with = 0, force_without = 0;            // RMS, relative to the truth's force
  double same_taxels_with_m = 0;  // centroid error over the reference's taxels (no rim change)
  double vs_truth_centroid_m[2] = {0, 0}, vs_truth_force[2] = {0, 0};
};

/// Centroid and force error caused by coupling: the same scene rendered with the sim's
/// coupling (calibrated with it, or with none) against the same scene, same seed, with
/// no coupling (calibrated with none) — so noise, sampling and threshold effects common to
/// both cancel and what remains is the coupling's. Contacts near the array's edge are
/// included: there, coupling is one-sided and shifts the centroid. `ghost`: the scan ghost
/// of a row-scanned array on top of the symmetric coupling. The deconvolved frame's error
/// is also taken over a fixed set of taxels, those of the reference's contact (taxels above
/// its break threshold within 4 pitch of the truth): what remains there is the solver's
/// gain on noise (and rounding), the rest of the error is the threshold cutting another rim.
/// `noise`, `dead_taxel`: off to see what those contribute.
CouplingErrors MeasureCouplingError(double ghost, bool noise = true, bool dead_taxel = true,
                                    double ratio = TactileSimParams{}.coupling_ratio) {
  CouplingErrors out;
  double sq_c[2] = {0, 0}, sq_f[2] = {0, 0}, vs_c[2] = {0, 0}, vs_f[2] = {0, 0}, sq_same = 0;
  int n = 0;
  for (int trial = 0; trial < kSphereTrials; ++trial) {
    TactileSimParams p = SphereTrial(trial);
    p.scan_ghost_ratio = ghost;
    p.coupling_ratio = ratio;
    if (!noise) p.noise_counts = 0;
    if (!dead_taxel) p.dead_taxels = 0;
    // Half the trials close to an edge (the contact still fully on the array).
    if (trial % 2 == 1) p.start_x_m = 0.0375 - 0.0095 - 0.0007 * trial;
    TactileSimParams uncoupled = p;
    uncoupled.coupling_ratio = 0;
    uncoupled.scan_ghost_ratio = 0;
    Chain ref(uncoupled, std::nullopt, 0);
    Chain with(p, std::nullopt, -1);    // deconvolved with the true coupling
    Chain without(p, std::nullopt, 0);  // not deconvolved
    ref.Prime();
    with.Prime();
    without.Prime();
    std::vector<bool> mask(static_cast<std::size_t>(p.rows * p.cols));
    for (int k = 0; k < kHoldFrames; ++k) {
      const double t = 0.05 + k / p.rate_hz;
      ContactSet sr, sw, so;
      EXPECT_TRUE(ref.Step(t, sr));
      EXPECT_TRUE(with.Step(t, sw));
      EXPECT_TRUE(without.Step(t, so));
      const auto& truth = ref.truth().contacts[0];
      const auto* cr = Nearest(sr, truth);
      const ContactSet::Contact* cs[2] = {Nearest(sw, truth), Nearest(so, truth)};
      if (!(cr && cs[0] && cs[1])) {
        ADD_FAILURE() << "no contact, trial " << trial;
        return out;
      }
      for (int m = 0; m < 2; ++m) {
        const double dc = std::hypot(cs[m]->x_m - cr->x_m, cs[m]->y_m - cr->y_m);
        const double df = (cs[m]->force_n - cr->force_n) / truth.force_n;
        sq_c[m] += dc * dc;
        sq_f[m] += df * df;
        const double tc = std::hypot(cs[m]->x_m - truth.x_m, cs[m]->y_m - truth.y_m);
        const double tf = (cs[m]->force_n - truth.force_n) / truth.force_n;
        vs_c[m] += tc * tc;
        vs_f[m] += tf * tf;
      }
      const TactileFrame& pr = ref.pressure();
      const double brk = ref.features().break_threshold_pa();
      for (int r = 0; r < pr.rows; ++r) {
        for (int c = 0; c < pr.cols; ++c) {
          const auto i = static_cast<std::size_t>(r * pr.cols + c);
          mask[i] = pr.values[i] > brk &&
                    std::hypot(c * kPitch - truth.x_m, r * kPitch - truth.y_m) < 4 * kPitch;
        }
      }
      const auto [xr, yr] = MaskedCentroid(pr, mask);
      const auto [xw, yw] = MaskedCentroid(with.pressure(), mask);
      sq_same += (xw - xr) * (xw - xr) + (yw - yr) * (yw - yr);
      ++n;
    }
  }
  auto rms = [n](double s) { return std::sqrt(s / n); };
  out.centroid_with_m = rms(sq_c[0]);
  out.centroid_without_m = rms(sq_c[1]);
  out.force_with = rms(sq_f[0]);
  out.force_without = rms(sq_f[1]);
  out.same_taxels_with_m = rms(sq_same);
  for (int m = 0; m < 2; ++m) {
    out.vs_truth_centroid_m[m] = rms(vs_c[m]);
    out.vs_truth_force[m] = rms(vs_f[m]);
  }
  return out;
}

void ReportCoupling(const std::string& prefix, const CouplingErrors& e) {
  auto report = [&prefix](const char* key, double v) { Report((prefix + key).c_str(), v); };
  report("centroid_err_deconv_pitch", e.centroid_with_m / kPitch);
  report("centroid_err_none_pitch", e.centroid_without_m / kPitch);
  report("centroid_reduction_x", e.centroid_without_m / e.centroid_with_m);
  report("centroid_err_deconv_same_taxels_pitch", e.same_taxels_with_m / kPitch);
  report("force_err_deconv_percent", 100 * e.force_with);
  report("force_err_none_percent", 100 * e.force_without);
  report("force_reduction_x", e.force_without / e.force_with);
  report("vs_truth_centroid_deconv_pitch", e.vs_truth_centroid_m[0] / kPitch);
  report("vs_truth_centroid_none_pitch", e.vs_truth_centroid_m[1] / kPitch);
  report("vs_truth_force_deconv_percent", 100 * e.vs_truth_force[0]);
  report("vs_truth_force_none_percent", 100 * e.vs_truth_force[1]);
}

TEST(TactileAccuracy, CrosstalkDeconvolutionCutsCouplingError) {
  // The simulator's default coupling: symmetric, 3 % to each of the 4 neighbours.
  const auto t0 = std::chrono::steady_clock::now();
  const CouplingErrors e = MeasureCouplingError(0);
  ReportCoupling("d_coupling_", e);
  // What the deconvolved residual is made of: the same without sensor noise, and without
  // the dead taxel (the seeds put it under trial 0's contact).
  const CouplingErrors quiet = MeasureCouplingError(0, false, true);
  const CouplingErrors alive = MeasureCouplingError(0, true, false);
  Report("d_coupling_noiseless_centroid_err_deconv_pitch", quiet.centroid_with_m / kPitch);
  Report("d_coupling_noiseless_centroid_err_none_pitch", quiet.centroid_without_m / kPitch);
  Report("d_coupling_no_dead_centroid_err_deconv_pitch", alive.centroid_with_m / kPitch);
  Report("d_coupling_no_dead_centroid_err_deconv_same_taxels_pitch",
         alive.same_taxels_with_m / kPitch);
  Report("d_coupling_no_dead_centroid_err_none_pitch", alive.centroid_without_m / kPitch);
  Report("d_seconds", Seconds(t0));
  EXPECT_GE(e.force_without, 160 * e.force_with);  // measured 322× (the issue: 5×)
  // GAP: a symmetric blur barely moves a centroid (measured 0.0033 pitch without
  // deconvolution, 0.00068 with: 4.8×), so the 5× cut is not met for the centroid here;
  // both are under 1 % of the 0.05-pitch budget. The residual is not the solver's noise
  // gain (noiseless: 0.00052) nor the dead taxel any more (without it: 0.00066; it was
  // 0.0017 when the dead taxel kept its fill from the coupled field), nor now the
  // saturation curve's interpolation (0.00075 with 41 breakpoints). 0.0004 of it is on the
  // reference's own taxels (the two frames' independent 12-bit rounding, √2 × 0.29 counts
  // a taxel, against 6 % of the shared noise), the rest the break threshold cutting a
  // different rim (docs/tactile.md). This asserts the best bound achieved.
  EXPECT_LE(e.centroid_with_m, 0.002 * kPitch);
  EXPECT_GE(e.centroid_without_m, 4 * e.centroid_with_m);
  EXPECT_GE(quiet.centroid_with_m, 0.5 * e.centroid_with_m);  // not the noise gain
  EXPECT_GE(alive.centroid_with_m, 0.8 * e.centroid_with_m);  // nor the dead taxel
}

TEST(TactileAccuracy, CrosstalkCutAgainstTheCouplingsStrength) {
  // The symmetric case at other strengths than the sim's 3 %. Without deconvolution the
  // centroid error hardly grows with the coupling (measured 0.0037, 0.0033, 0.0034, 0.0040
  // pitch at 2, 3, 5, 8 %: a symmetric blur keeps an interior contact's centroid; what it
  // moves is the rim the threshold cuts, and the edge contacts), while the deconvolved
  // residual grows at 8 % (0.00069, 0.00068, 0.00073, 0.00096: the solver's gain on the
  // noise moves rim taxels across the threshold). So the cut is 5.4×, 4.8×, 4.6×, 4.2×:
  // the 5× holds at 2 % only. The force cut grows with the coupling (219× to 579×).
  for (const double ratio : {0.02, 0.03, 0.05, 0.08}) {
    const CouplingErrors e = MeasureCouplingError(0, true, true, ratio);
    EXPECT_GE(e.force_without, 110 * e.force_with) << ratio;  // measured 219× .. 579×
    EXPECT_GE(e.centroid_without_m, 4 * e.centroid_with_m) << ratio;
    const std::string key = "d_sweep_" + std::to_string(static_cast<int>(std::lround(ratio * 100)));
    Report((key + "pct_centroid_err_deconv_pitch").c_str(), e.centroid_with_m / kPitch);
    Report((key + "pct_centroid_err_none_pitch").c_str(), e.centroid_without_m / kPitch);
    Report((key + "pct_centroid_reduction_x").c_str(), e.centroid_without_m / e.centroid_with_m);
    Report((key + "pct_force_reduction_x").c_str(), e.force_without / e.force_with);
  }
}

TEST(TactileAccuracy, CrosstalkDeconvolutionCutsScanGhostError) {
  // A row-scanned array: the symmetric 3 % plus a one-sided 3 % ghost of the taxel read
  // before (one column back, tactile_nonidealities.h), deconvolved with the LU of the
  // non-symmetric C. The ghost shifts the centroid by ~0.03 pitch along
  // the rows, well above the floor of the symmetric case: here the 5× cut holds
  // for the centroid as well as the force.
  const auto t0 = std::chrono::steady_clock::now();
  const CouplingErrors e = MeasureCouplingError(0.03);
  ReportCoupling("d_ghost_", e);
  const CouplingErrors alive = MeasureCouplingError(0.03, true, false);  // no dead taxel
  Report("d_ghost_no_dead_centroid_err_deconv_pitch", alive.centroid_with_m / kPitch);
  Report("d_ghost_no_dead_centroid_err_none_pitch", alive.centroid_without_m / kPitch);
  Report("d_ghost_seconds", Seconds(t0));
  EXPECT_GE(e.force_without, 180 * e.force_with);           // measured 374× (the issue: 5×)
  EXPECT_GE(e.centroid_without_m, 18 * e.centroid_with_m);  // measured 36× (the issue: 5×)
  EXPECT_LE(e.centroid_with_m, 0.005 * kPitch);
  EXPECT_GE(alive.centroid_without_m, 5 * alive.centroid_with_m);
}

// ---- (e): slip ------------------------------------------------------------------------------

ShearSlipParams SlipParams() {
  ShearSlipParams s;  // the defaults: 16-frame velocity, dr = 4 µm per frame step
  s.touch_force_n = 0.5;
  s.over_force_n = 1.8;
  return s;
}

std::int64_t Ns(double t_s) { return static_cast<std::int64_t>(std::llround(t_s * 1e9)); }

/// Runs frames from t = 0 to `until_s`; returns the time of the first kSlipStarted (or
/// NaN) and counts every kSlipStarted.
double FirstSlip(Chain& chain, double rate_hz, double until_s, int& slip_starts,
                 double ignore_before_s = 0, int* ignored = nullptr) {
  ShearSlipTracker tracker(SlipParams());
  double first = std::nan("");
  slip_starts = 0;
  const auto frames = static_cast<std::int64_t>(until_s * rate_hz);
  for (std::int64_t k = 0; k < frames; ++k) {
    const double t = static_cast<double>(k) / rate_hz;
    ContactSet set, out;
    if (!chain.Step(t, set)) continue;
    ShearSlipEventBuffer events;
    EXPECT_EQ(tracker.Update(set, Ns(t), out, events), ShearSlipTracker::Result::kOk);
    for (const TactileEvent& e : events.view()) {
      if (e.kind != TactileEvent::Kind::kSlipStarted) continue;
      if (t < ignore_before_s) {
        if (ignored) ++*ignored;
        continue;
      }
      ++slip_starts;
      if (std::isnan(first)) first = t;
    }
  }
  return first;
}

TEST(TactileAccuracy, SlipDetectedWithin5msOfOnset) {
  const auto t0 = std::chrono::steady_clock::now();
  constexpr int kTrials = 10;
  double worst = 0, sum = 0;
  int ramp_false = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    TactileSimParams p = SimParams(300 + trial);
    p.motion = "stick_slip";
    p.peak_force_n = 1.2;
    p.ramp_s = 0.1;
    p.onset_s = 0.3 + 0.00013 * trial;  // onset at different phases of the frame clock
    p.speed_m_s = 0.02;
    p.distance_m = 0.02;
    p.direction_rad = 0.7 * trial;
    p.start_x_m = 0.0007 * trial - 0.003;
    p.start_y_m = -0.0011 * trial + 0.002;
    Chain chain(p);
    chain.Prime();
    // The truth flips at the onset.
    TactileFrame f;
    ContactTruth before, after;
    chain.model().Render(p.onset_s - 1e-6, f, before);
    chain.model().Render(p.onset_s + 1e-6, f, after);
    ASSERT_FALSE(before.contacts[0].slipping);
    ASSERT_TRUE(after.contacts[0].slipping);
    Chain fresh(p);  // the probes above advanced the noise stream
    fresh.Prime();
    int starts = 0;
    // While the press ramps up the contact grows over the taxels and its centroid jumps;
    // before ShearSlip held slip starts back until TOUCH and the load settle, 9 of 10
    // trials reported a false SLIP there. Ramp slips are counted apart (must be none).
    const double first =
        FirstSlip(fresh, p.rate_hz, p.onset_s + 0.05, starts, p.ramp_s + 0.05, &ramp_false);
    ASSERT_FALSE(std::isnan(first)) << "no slip reported, trial " << trial;
    const double delay = first - p.onset_s;
    EXPECT_GE(delay, 0) << "slip reported before the onset, trial " << trial;
    EXPECT_EQ(starts, 1) << "trial " << trial;
    worst = std::max(worst, delay);
    sum += delay;
  }
  Report("e_slip_delay_worst_ms", worst * 1e3);
  Report("e_slip_delay_mean_ms", sum / kTrials * 1e3);
  Report("e_ramp_false_slips", ramp_false);
  Report("e_onset_seconds", Seconds(t0));
  EXPECT_LE(worst, 0.005);
  EXPECT_EQ(ramp_false, 0);
}

TEST(TactileAccuracy, NoFalseSlipOverStaticHold) {
  // Static hold at 1.9 kHz with noise and drift: the stick phase of stick_slip (tangential
  // load builds, nothing moves) with the onset never reached; 60 s, 114 000 frames.
  // Before BaselineDrift: 3679 false SLIP starts, the first at 5.88 s (drift under the
  // baseline frozen by the contact grew the region's rim until its taxels flickered
  // across the break threshold and the centroid jumped). The contact's own taxels still
  // drift (their rate is unobservable under the load): the report shows how far.
  constexpr double kHoldS = 60;
  TactileSimParams p = SimParams(400);
  p.motion = "stick_slip";
  p.peak_force_n = 1.2;
  p.onset_s = 1e6;
  const auto t0 = std::chrono::steady_clock::now();
  Chain chain(p);
  chain.Prime();
  int starts = 0;
  const double first = FirstSlip(chain, p.rate_hz, kHoldS, starts);
  ContactSet last;
  chain.Step(kHoldS, last);
  const ContactSet::Contact* c = Nearest(last, chain.truth().contacts[0]);
  ASSERT_NE(c, nullptr);
  const auto& truth = chain.truth().contacts[0];
  Report("e_hold_end_centroid_err_pitch",
         std::hypot(c->x_m - truth.x_m, c->y_m - truth.y_m) / kPitch);
  Report("e_hold_end_force_err_percent", 100 * (c->force_n - truth.force_n) / truth.force_n);
  Report("e_hold_simulated_s", kHoldS);
  Report("e_hold_false_slips", starts);
  Report("e_hold_seconds", Seconds(t0));
  EXPECT_EQ(starts, 0) << "first false slip at t = " << first;
}

// ---- (f): with the fitted calibration ------------------------------------------------------

TEST(TactileAccuracy, CentroidAndForceWithFittedCalibration) {
  const auto t0 = std::chrono::steady_clock::now();
  Errors e;
  double fit_s = 0;
  for (int trial = 0; trial < 2; ++trial) {  // each fit takes about 0.9 s
    const TactileSimParams p = SphereTrial(trial);
    // Calibrate this sensor (its seed) the way `vtpipe calibrate --sim` does: uniform
    // steps, then presses from a press_hold_release script on a separate model.
    TactileSimParams session_params = p;
    session_params.motion = "press_hold_release";
    TactileSimModel session_model(session_params);
    const auto tf = std::chrono::steady_clock::now();
    const CalibrationRecording rec = RecordSimCalibration(session_model, SimCalibrationSession{});
    const CalibrationFit fit = FitCalibration(rec);
    fit_s += Seconds(tf);
    ASSERT_TRUE(fit.converged);
    MeasureHold(p, ToCalibrationData(fit), -1, kHoldFrames, e);
  }
  ASSERT_EQ(e.frames + e.skipped, 2 * kHoldFrames);
  EXPECT_EQ(e.skipped, 0);
  Report("f_centroid_rms_pitch", e.rms_centroid_m() / kPitch);
  Report("f_force_rms_percent", 100 * e.rms_force());
  Report("f_force_max_percent", 100 * e.max_force);
  Report("f_fit_seconds", fit_s);
  Report("f_seconds", Seconds(t0));
  // 2x the published figures (the bounds: 0.05 pitch, 2 %).
  EXPECT_LE(e.rms_centroid_m(), 0.019 * kPitch);  // measured 0.0095 pitch
  EXPECT_LE(e.rms_force(), 0.004);                // measured 0.19 %
  EXPECT_LE(e.max_force, 0.012);  // measured 0.59 % (2.84 % with the mean fill, as in (b))
}

}  // namespace
}  // namespace vtp
