#include "stages/tactile/contact_features.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <random>
#include <vector>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "stages/builtin_catalog.h"
#include "stages/tactile/contact_blob.h"
#include "tests/testing/expect_config_error.h"
#include "tests/testing/stage_harness.h"

// Counts heap allocations while g_count_allocations is set: the hot path must have none.
// operator new and delete are replaced as a pair over std::malloc and std::free, called
// through pointers so that GCC does not pair them with the operators itself and warn.
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
void* (*volatile g_malloc)(std::size_t) = &std::malloc;
void (*volatile g_free)(void*) = &std::free;
}  // namespace
void* operator new(std::size_t n) {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = g_malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { g_free(p); }
void operator delete(void* p, std::size_t) noexcept { g_free(p); }

namespace vtp {
namespace {

constexpr double kPitch = 0.005;

/// A pressure frame of any size (a TactileFrame holds at most 32 × 32).
struct Frame {
  int rows = 16;
  int cols = 16;
  double pitch_m = kPitch;
  std::vector<float> values = std::vector<float>(static_cast<std::size_t>(rows * cols), 0.0f);

  Frame() = default;
  Frame(int r, int c, double pitch = kPitch)
      : rows(r), cols(c), pitch_m(pitch), values(static_cast<std::size_t>(r * c), 0.0f) {}
  TaxelGrid grid() const { return {rows, cols, pitch_m, values}; }
  Frame& Add(const HertzBlob& blob) {
    AddHertzBlob(blob, rows, cols, pitch_m, values, 24);
    return *this;
  }
  Frame& Noise(std::mt19937& rng, double std_pa) {
    std::normal_distribution<float> n(0.0f, static_cast<float>(std_pa));
    for (float& v : values) v += n(rng);
    return *this;
  }
  float& at(int r, int c) { return values[static_cast<std::size_t>(r * cols + c)]; }
};

HertzBlob Round(double x_m, double y_m, double force_n, double radius_m) {
  return {x_m, y_m, force_n, radius_m, radius_m, 0};
}

/// Noiseless input: no estimate, a tiny floor, so every loaded taxel counts.
ContactFeaturesParams Exact() {
  ContactFeaturesParams p;
  p.threshold_pa = 1e-3;
  p.noise_frames = 0;
  return p;
}

struct Output {
  ContactSet set;
  ContactEventBuffer events;
};

Output Extract(ContactFeatureExtractor& x, const Frame& f, double radius_m = 0) {
  Output run;
  EXPECT_EQ(x.Update(f.grid(), radius_m, run.set, run.events),
            ContactFeatureExtractor::Result::kOk);
  return run;
}

double AngleError(double a, double b) {
  double d = std::fmod(a - b, M_PI);
  if (d > M_PI / 2) d -= M_PI;
  if (d < -M_PI / 2) d += M_PI;
  return std::fabs(d);
}

TEST(ContactFeatureExtractor, CentroidIsSubTaxelAccurateOnIntegratedBlobs) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> where(5 * kPitch, 10 * kPitch);
  for (const double radius_taxels : {1.6, 2.5}) {  // 3×3 and 5×5 taxels covered, at least
    ContactFeatureExtractor x(Exact(), 256);
    double sum2 = 0;
    const int n = 200;
    for (int i = 0; i < n; ++i) {
      const double cx = where(rng), cy = where(rng);
      const Output run = Extract(x, Frame().Add(Round(cx, cy, 1.0, radius_taxels * kPitch)));
      ASSERT_EQ(run.set.count, 1);
      ASSERT_GE(run.set.contacts[0].taxels, 9);
      const double ex = run.set.contacts[0].x_m - cx, ey = run.set.contacts[0].y_m - cy;
      sum2 += ex * ex + ey * ey;
    }
    const double rms_taxels = std::sqrt(sum2 / n) / kPitch;
    std::printf("centroid RMS error, radius %.1f taxels: %.4f pitch\n", radius_taxels, rms_taxels);
    EXPECT_LE(rms_taxels, 0.05);
  }
}

/// A 3 × 3 contact of 1 kPa taxels centred on row 8, column 8 of the 16 × 16 array.
Frame ThreeByThreeContactOf1kPa() {
  Frame f;
  for (int r = 7; r <= 9; ++r) {
    for (int c = 7; c <= 9; ++c) f.at(r, c) = 1000;
  }
  return f;
}

TEST(ContactFeatureExtractor, ARimTaxelCrossingTheBreakThresholdMovesOnlyThePressureCentroid) {
  // A 3 × 3 contact of 1 kPa taxels (threshold 100 Pa, hysteresis 0.5: break 50 Pa); a
  // taxel two columns right of the centre reads 49 Pa, then 51 Pa. With pressure weights
  // it joins with 51 Pa: the centroid jumps 51·2/9051 pitch (56 µm); above the break it
  // joins with 1 Pa against 9 × 950: 1·2/8551 pitch (1.2 µm).
  ContactFeaturesParams p;
  p.threshold_pa = 100;
  p.noise_frames = 0;
  for (const bool above : {false, true}) {
    p.centroid_above_break = above;
    ContactFeatureExtractor x(p, 256);
    Frame f = ThreeByThreeContactOf1kPa();
    f.at(8, 10) = 49;
    const double before = Extract(x, f).set.contacts[0].x_m;
    f.at(8, 10) = 51;
    const Output run = Extract(x, f);
    ASSERT_EQ(run.set.count, 1);
    EXPECT_EQ(run.set.contacts[0].taxels, 10);
    const double jump_m = run.set.contacts[0].x_m - before;
    EXPECT_NEAR(before, 8 * kPitch, 1e-12);
    if (above) {
      EXPECT_NEAR(jump_m, 1.0 * 2 * kPitch / (9 * 950 + 1), 1e-9);
    } else {
      EXPECT_NEAR(jump_m, 51.0 * 2 * kPitch / 9051, 1e-9);
    }
    // The force is Σ p·A either way.
    EXPECT_NEAR(run.set.contacts[0].force_n, 9051 * kPitch * kPitch, 1e-9);
  }
}

TEST(ContactFeatureExtractor, AFaintBlobARimTaxelConnectsMovesNoCentroidAboveTheMake) {
  // The 3 × 3 contact of 1 kPa (make 100 Pa, break 50 Pa) and, beyond a 49 Pa taxel at
  // column 10, a blob of three 90 Pa taxels (above break, below make: no contact of its
  // own). The 49 Pa taxel reads 51: the blob joins the region. Above the break its
  // weights 1 + 3 · 40 move the centroid by (1·2 + 40·(3 + 4 + 4)) / (9·950 + 121) pitch
  // (255 µm); above the make every new taxel weighs 0: it stays.
  ContactFeaturesParams p;
  p.threshold_pa = 100;
  p.noise_frames = 0;
  for (const bool make : {false, true}) {
    p.centroid_above_break = true;
    p.centroid_above_make = make;
    ContactFeatureExtractor x(p, 256);
    Frame f = ThreeByThreeContactOf1kPa();
    f.at(8, 10) = 49;
    f.at(8, 11) = f.at(8, 12) = f.at(7, 12) = 90;
    const Output first = Extract(x, f);
    ASSERT_EQ(first.set.count, 1);
    EXPECT_EQ(first.set.contacts[0].taxels, 9);
    const double before = first.set.contacts[0].x_m;
    EXPECT_NEAR(before, 8 * kPitch, 1e-12);
    f.at(8, 10) = 51;
    const Output run = Extract(x, f);
    ASSERT_EQ(run.set.count, 1);
    EXPECT_EQ(run.set.contacts[0].taxels, 13);
    const double jump_m = run.set.contacts[0].x_m - before;
    if (make) {
      EXPECT_NEAR(jump_m, 0, 1e-12);
    } else {
      EXPECT_NEAR(jump_m, (1.0 * 2 + 40.0 * 11) * kPitch / (9 * 950 + 121), 1e-9);
    }
  }
}

TEST(ContactFeatureExtractor, ForceIsTheSumOfRegionPressureTimesTaxelArea) {
  ContactFeaturesParams p = Exact();
  p.threshold_pa = 200;  // the blob's rim is below break (100 Pa): excluded from the sum
  p.hysteresis_ratio = 0.5;
  ContactFeatureExtractor x(p, 256);
  const Frame f = Frame().Add(Round(7.3 * kPitch, 8.6 * kPitch, 1.2, 2.2 * kPitch));
  const Output run = Extract(x, f);
  ASSERT_EQ(run.set.count, 1);
  double sum = 0, peak = 0;
  int taxels = 0;
  for (const float v : f.values) {
    if (v > 100) {
      sum += v;
      ++taxels;
    }
    peak = std::max(peak, static_cast<double>(v));
  }
  const ContactSet::Contact& c = run.set.contacts[0];
  EXPECT_NEAR(c.force_n, sum * kPitch * kPitch, 1e-12 * c.force_n);
  EXPECT_EQ(c.taxels, taxels);
  EXPECT_DOUBLE_EQ(c.area_m2, taxels * kPitch * kPitch);
  EXPECT_DOUBLE_EQ(c.peak_pressure_pa, peak);
  // With the floor at zero, every loaded taxel counts and the force is the blob's.
  ContactFeatureExtractor all(Exact(), 256);
  EXPECT_NEAR(Extract(all, f).set.contacts[0].force_n, 1.2, 1.2 * 1e-3);
}

TEST(ContactFeatureExtractor, OrientationOfElongatedBlobsWithinTwoDegrees) {
  ContactFeatureExtractor x(Exact(), 256);
  double worst = 0;
  for (int deg = -85; deg <= 90; deg += 5) {
    const double angle = deg * M_PI / 180;
    HertzBlob blob{7.7 * kPitch, 7.2 * kPitch, 1.0, 3.0 * kPitch, 1.2 * kPitch, angle};
    const Output run = Extract(x, Frame().Add(blob));
    ASSERT_EQ(run.set.count, 1);
    const double o = run.set.contacts[0].orientation_rad;
    EXPECT_GT(o, -M_PI / 2);
    EXPECT_LE(o, M_PI / 2);
    worst = std::max(worst, AngleError(o, angle));
  }
  std::printf("worst orientation error: %.3f deg\n", worst * 180 / M_PI);
  EXPECT_LE(worst, 2 * M_PI / 180);
}

TEST(ContactFeatureExtractor, EccentricityGrowsWithElongation) {
  ContactFeatureExtractor x(Exact(), 256);
  double previous = -1;
  for (const double aspect : {1.0, 1.5, 2.5, 4.0}) {
    const double b = 1.5 * kPitch;
    HertzBlob blob{7.5 * kPitch, 7.5 * kPitch, 1.0, aspect * b, b, 0.4};
    const double e = Extract(x, Frame().Add(blob)).set.contacts[0].eccentricity;
    if (aspect == 1.0) {
      EXPECT_LT(e, 0.2);
    }
    EXPECT_GT(e, previous);
    EXPECT_LT(e, 1.0);
    previous = e;
  }
}

TEST(ContactFeatureExtractor, SegmentsSeparatedContactsLargestFirst) {
  ContactFeatureExtractor x(Exact(), 256);
  Frame f;
  f.Add(Round(3.4 * kPitch, 4.1 * kPitch, 0.7, 1.8 * kPitch));
  f.Add(Round(11.2 * kPitch, 10.7 * kPitch, 1.5, 2.0 * kPitch));
  f.Add(Round(12.0 * kPitch, 2.5 * kPitch, 0.3, 1.6 * kPitch));
  const Output run = Extract(x, f);
  ASSERT_EQ(run.set.count, 3);
  const double expected[3][3] = {{11.2, 10.7, 1.5}, {3.4, 4.1, 0.7}, {12.0, 2.5, 0.3}};
  for (int i = 0; i < 3; ++i) {
    const ContactSet::Contact& c = run.set.contacts[static_cast<std::size_t>(i)];
    EXPECT_NEAR(c.x_m, expected[i][0] * kPitch, 0.05 * kPitch) << i;
    EXPECT_NEAR(c.y_m, expected[i][1] * kPitch, 0.05 * kPitch) << i;
    EXPECT_NEAR(c.force_n, expected[i][2], 2e-3 * expected[i][2]) << i;
  }
  EXPECT_NE(run.set.contacts[0].id, run.set.contacts[1].id);
}

TEST(ContactFeatureExtractor, FourOrEightConnectivity) {
  Frame f(6, 6);
  f.at(2, 2) = 500;
  f.at(3, 3) = 400;  // touches the first only diagonally
  ContactFeaturesParams p = Exact();
  p.connectivity = 8;
  ContactFeatureExtractor eight(p, 36);
  EXPECT_EQ(Extract(eight, f).set.count, 1);
  p.connectivity = 4;
  ContactFeatureExtractor four(p, 36);
  const Output run = Extract(four, f);
  ASSERT_EQ(run.set.count, 2);
  EXPECT_EQ(run.set.contacts[0].x_m, 2 * kPitch);  // the larger first
  EXPECT_EQ(run.set.contacts[0].eccentricity, 0);  // one taxel
}

TEST(ContactFeatureExtractor, ThresholdFromTheNoiseOfContactFreeFrames) {
  std::mt19937 rng(3);
  const double sigma = 10;
  ContactFeaturesParams p;
  p.threshold_pa = 1;
  p.noise_frames = 100;
  p.noise_k = 6;
  ContactFeatureExtractor x(p, 256);
  // Contacts during the estimate are not mistaken for noise.
  for (int i = 0; i < 150; ++i) {
    Frame f;
    if (i % 3 == 0) f.Add(Round(8 * kPitch, 8 * kPitch, 1.0, 2 * kPitch));
    Extract(x, f.Noise(rng, sigma));
  }
  ASSERT_TRUE(x.noise_ready());
  EXPECT_NEAR(x.noise_std_pa(), sigma, 0.03 * sigma);
  EXPECT_DOUBLE_EQ(x.make_threshold_pa(), 6 * x.noise_std_pa());
  EXPECT_DOUBLE_EQ(x.break_threshold_pa(), 3 * x.noise_std_pa());
  // Pure noise then finds nothing; a contact of a few noise σ is found.
  int false_contacts = 0;
  for (int i = 0; i < 3000; ++i) false_contacts += Extract(x, Frame().Noise(rng, sigma)).set.count;
  EXPECT_EQ(false_contacts, 0);
  Frame weak;
  weak.Add(Round(8 * kPitch, 8 * kPitch, 0.02, 2 * kPitch));  // peak ≈ 19 σ
  EXPECT_EQ(Extract(x, weak.Noise(rng, sigma)).set.count, 1);
}

/// Events of a sequence whose peak pressure hovers around the make threshold.
int HoverEvents(double hysteresis_ratio, int& makes) {
  ContactFeaturesParams p;
  p.threshold_pa = 100;
  p.noise_frames = 0;
  p.hysteresis_ratio = hysteresis_ratio;
  ContactFeatureExtractor x(p, 256);
  std::mt19937 rng(11);
  // A round Hertz blob of radius a has peak 3F/(2πa²): this one peaks at 1 Pa.
  const double a = 2 * kPitch;
  const Frame unit = Frame().Add(Round(8 * kPitch, 8 * kPitch, 2 * M_PI * a * a / 3, a));
  int events = 0;
  makes = 0;
  for (int i = 0; i < 2000; ++i) {
    // Peak 150 Pa for the first frames (made), then 100 ± 20 Pa, plus 5 Pa noise.
    const double peak = i < 20 ? 150 : 100 + 20 * std::sin(i * 0.05);
    Frame f;
    for (std::size_t k = 0; k < f.values.size(); ++k) {
      f.values[k] = static_cast<float>(peak * unit.values[k]);
    }
    const Output run = Extract(x, f.Noise(rng, 5));
    for (const TactileEvent& e : run.events.view()) {
      if (e.contact_id == 0) continue;  // array events mirror the contact's here
      ++events;
      if (e.kind == TactileEvent::Kind::kContactMade) ++makes;
    }
  }
  return events;
}

TEST(ContactFeatureExtractor, HysteresisStopsChatterNearTheThreshold) {
  int makes = 0;
  EXPECT_EQ(HoverEvents(0.5, makes), 1);  // made once, never broken
  EXPECT_EQ(makes, 1);
  EXPECT_GT(HoverEvents(1.0, makes), 10);  // without hysteresis: chatter
}

TEST(ContactFeatureExtractor, WindowAverageDelaysByHalfTheWindow) {
  for (const int n : {5, 20}) {
    ContactFeaturesParams p = Exact();
    p.window_frames = n;
    ContactFeatureExtractor x(p, 256);
    const double speed = 0.02 * kPitch;  // per frame
    for (int k = 0; k < 100; ++k) {
      const double cx = 5 * kPitch + speed * k;
      const Output run = Extract(x, Frame().Add(Round(cx, 7.5 * kPitch, 1.0, 2 * kPitch)));
      ASSERT_EQ(run.set.count, 1);
      const ContactSet::Contact& c = run.set.contacts[0];
      if (k < n) {
        // Filling: the average of the frames so far, centred (k/2 frames back).
        EXPECT_NEAR(c.x_m, 5 * kPitch + speed * k / 2, 0.02 * kPitch) << k;
      } else {
        EXPECT_NEAR(c.x_m, cx - speed * (n - 1) / 2.0, 0.02 * kPitch) << k;
      }
    }
  }
  // A force step reaches full force after N frames, linearly.
  ContactFeaturesParams p = Exact();
  p.window_frames = 4;
  ContactFeatureExtractor x(p, 256);
  for (int k = 0; k < 4; ++k) Extract(x, Frame());
  const Frame loaded = Frame().Add(Round(7.5 * kPitch, 7.5 * kPitch, 1.0, 2 * kPitch));
  for (int k = 1; k <= 6; ++k) {
    const double expected = std::min(k, 4) / 4.0;
    EXPECT_NEAR(Extract(x, loaded).set.contacts[0].force_n, expected, 2e-3) << k;
  }
}

TEST(ContactFeatureExtractor, WindowLowersTheEstimatedNoise) {
  std::mt19937 rng(5);
  ContactFeaturesParams p;
  p.noise_frames = 200;
  p.window_frames = 16;
  ContactFeatureExtractor x(p, 256);
  for (int i = 0; i < 216; ++i) Extract(x, Frame().Noise(rng, 20));
  ASSERT_TRUE(x.noise_ready());
  EXPECT_NEAR(x.noise_std_pa(), 20 / 4.0, 0.1 * 5);
}

TEST(ContactFeatureExtractor, ObjectAngleOnACylinderIsArcOverRadius) {
  // The grasping paper's fingertip: 8 × 8 taxels, 2 mm pitch, on a 10 mm radius.
  const double pitch = 0.002, radius = 0.010;
  ContactFeatureExtractor x(Exact(), 64);
  for (const double arc_m : {-0.0025, 0.0, 0.0015, 0.0025}) {
    const double cx = 3.5 * pitch + arc_m;  // the middle column is at 3.5 pitch
    Frame f(8, 8, pitch);
    f.Add(Round(cx, 3.2 * pitch, 0.5, 1.5 * pitch));
    const Output run = Extract(x, f, radius);
    ASSERT_EQ(run.set.count, 1);
    EXPECT_NEAR(run.set.contacts[0].phi_rad, arc_m / radius, 0.05 * pitch / radius) << arc_m;
    EXPECT_EQ(Extract(x, f, 0).set.contacts[0].phi_rad, 0);  // flat: no angle
  }
}

TEST(ContactFeatureExtractor, MakeAndBreakEventsPerContactAndForTheArray) {
  ContactFeatureExtractor x(Exact(), 256);
  const HertzBlob a = Round(4 * kPitch, 4 * kPitch, 1.0, 2 * kPitch);
  const HertzBlob b = Round(11 * kPitch, 11 * kPitch, 0.5, 2 * kPitch);
  using K = TactileEvent::Kind;
  struct Expected {
    K kind;
    std::int32_t id;
    std::uint32_t flags;
  };
  auto check = [](const Output& run, std::vector<Expected> expected) {
    ASSERT_EQ(run.events.size(), static_cast<int>(expected.size()));
    for (int i = 0; i < run.events.size(); ++i) {
      EXPECT_EQ(run.events[i].kind, expected[static_cast<std::size_t>(i)].kind) << i;
      EXPECT_EQ(run.events[i].contact_id, expected[static_cast<std::size_t>(i)].id) << i;
      EXPECT_EQ(run.events[i].flags, expected[static_cast<std::size_t>(i)].flags) << i;
    }
  };
  check(Extract(x, Frame()), {});
  Output r = Extract(x, Frame().Add(a));
  check(r, {{K::kContactMade, 0, kFlagTouch}, {K::kContactMade, 1, kFlagTouch}});
  EXPECT_NEAR(r.events[1].force_n, 1.0, 2e-3);
  check(Extract(x, Frame().Add(a)), {});
  r = Extract(x, Frame().Add(a).Add(b));
  check(r, {{K::kContactMade, 2, kFlagTouch}});
  EXPECT_EQ(r.set.contacts[0].id, 1);
  EXPECT_EQ(r.set.contacts[1].id, 2);
  r = Extract(x, Frame().Add(b));
  check(r, {{K::kContactBroken, 1, kFlagTouch}});
  EXPECT_NEAR(r.events[0].force_n, 1.0, 2e-3);  // its last force
  EXPECT_EQ(r.set.contacts[0].id, 2);
  check(Extract(x, Frame()),
        {{K::kContactBroken, 2, kFlagSearch}, {K::kContactBroken, 0, kFlagSearch}});
}

TEST(ContactFeatureExtractor, IdsFollowASlidingContactAndNewOnesDoNotReuseThem) {
  ContactFeatureExtractor x(Exact(), 256);
  int events = 0;
  for (int k = 0; k < 300; ++k) {
    const double cx = 3 * kPitch + k * 0.03 * kPitch;  // 9 taxels in 300 frames
    const Output run = Extract(x, Frame().Add(Round(cx, 7 * kPitch, 1.0, 2 * kPitch)));
    ASSERT_EQ(run.set.count, 1);
    EXPECT_EQ(run.set.contacts[0].id, 1);
    events += run.events.size();
  }
  EXPECT_EQ(events, 2);  // made: array and contact
  Extract(x, Frame());
  EXPECT_EQ(
      Extract(x, Frame().Add(Round(8 * kPitch, 8 * kPitch, 1.0, 2 * kPitch))).set.contacts[0].id,
      2);
}

TEST(ContactFeatureExtractor, WorksBeyondAFrameOnA64By64Grid) {
  ContactFeatureExtractor x(Exact(), 64 * 64);
  Frame f(64, 64, 0.001);
  f.Add(Round(10.3e-3, 50.2e-3, 0.8, 3e-3));
  f.Add({40.1e-3, 20.6e-3, 1.6, 6e-3, 2.5e-3, 0.7});
  f.Add(Round(55.0e-3, 55.0e-3, 0.2, 2e-3));
  const Output run = Extract(x, f);
  ASSERT_EQ(run.set.count, 3);
  EXPECT_NEAR(run.set.contacts[0].x_m, 40.1e-3, 2e-5);
  EXPECT_NEAR(run.set.contacts[0].orientation_rad, 0.7, 1 * M_PI / 180);
  EXPECT_NEAR(run.set.contacts[1].y_m, 50.2e-3, 2e-5);
  // Bigger than the scratch: refused, not overrun.
  ContactFeatureExtractor small(Exact(), 1024);
  ContactSet set;
  ContactEventBuffer events;
  EXPECT_EQ(small.Update(f.grid(), 0, set, events), ContactFeatureExtractor::Result::kBadShape);
}

TEST(ContactFeatureExtractor, KeepsTheLargestContactsWhenThereAreTooMany) {
  Frame f(30, 30, 0.001);
  for (int i = 0; i < 10; ++i) f.at(1 + 3 * (i % 9), 1 + 3 * (i / 9)) = 100.0f + i;
  ContactFeatureExtractor x(Exact(), 900);
  const Output run = Extract(x, f);
  ASSERT_EQ(run.set.count, ContactSet::kMaxContacts);
  EXPECT_EQ(run.set.contacts[0].peak_pressure_pa, 109);
  EXPECT_EQ(run.set.contacts[7].peak_pressure_pa, 102);
  EXPECT_EQ(x.dropped_contacts(), 2);
}

TEST(ContactFeatureExtractor, DoesNotAllocatePerFrame) {
  ContactFeaturesParams p;
  p.window_frames = 20;
  p.noise_frames = 50;
  ContactFeatureExtractor x(p, 256);
  std::mt19937 rng(1);
  std::vector<Frame> frames(8);
  for (int i = 0; i < 8; ++i) {
    if (i >= 4)
      frames[static_cast<std::size_t>(i)].Add(Round((4 + i) * kPitch, 7 * kPitch, 1, 0.01));
    frames[static_cast<std::size_t>(i)].Noise(rng, 10);
  }
  ContactSet set;
  ContactEventBuffer events;
  // The counter works: a vector of a size the compiler cannot know allocates.
  g_allocations = 0;
  g_count_allocations = true;
  std::vector<float> probe(static_cast<std::size_t>(g_allocations.load() + 8));
  g_count_allocations = false;
  ASSERT_EQ(g_allocations.load(), 1);
  probe.clear();
  g_allocations = 0;
  g_count_allocations = true;
  for (int k = 0; k < 400; ++k)
    x.Update(frames[static_cast<std::size_t>(k / 50)].grid(), 0, set, events);
  g_count_allocations = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(x.noise_ready());
}

TEST(ContactFeatureExtractor, RejectsNonFiniteFramesWithoutChangingState) {
  ContactFeatureExtractor x(Exact(), 256);
  Frame f;
  f.Add(Round(8 * kPitch, 8 * kPitch, 1.0, 2 * kPitch));
  Extract(x, f);
  f.at(0, 0) = std::nanf("");
  ContactSet set;
  ContactEventBuffer events;
  EXPECT_EQ(x.Update(f.grid(), 0, set, events), ContactFeatureExtractor::Result::kNotFinite);
  f.at(0, 0) = 0;
  EXPECT_TRUE(Extract(x, f).events.empty());  // the contact continues
}

TEST(ContactFeatureExtractor, AnotherShapeEndsTheContactsAndStartsAfresh) {
  ContactFeatureExtractor x(Exact(), 256);
  Extract(x, Frame().Add(Round(8 * kPitch, 8 * kPitch, 1.0, 2 * kPitch)));
  Frame other(8, 8);
  other.Add(Round(4 * kPitch, 4 * kPitch, 1.0, 2 * kPitch));
  const Output run = Extract(x, other);
  ASSERT_EQ(run.events.size(), 2);
  EXPECT_EQ(run.events[0].kind, TactileEvent::Kind::kContactBroken);
  EXPECT_EQ(run.events[0].contact_id, 1);
  EXPECT_EQ(run.events[1].kind, TactileEvent::Kind::kContactMade);
  EXPECT_EQ(run.events[1].contact_id, 2);
  EXPECT_EQ(run.set.contacts[0].id, 2);
}

// ---- the stage --------------------------------------------------------------------------

TactileFrame PressureFrame(int rows, int cols, double pitch, const HertzBlob& blob) {
  TactileFrame f;
  f.sensor_id = 7;
  f.rows = rows;
  f.cols = cols;
  f.pitch_m = pitch;
  f.unit = TactileUnit::kPressurePa;
  AddHertzBlob(blob, rows, cols, pitch, std::span<float>(f.values.data(), f.values.size()));
  return f;
}

TEST(ContactFeaturesStage, EmitsContactsAndEventsWithTheFrameOrigin) {
  ContactFeatures stage(Exact());
  testing::StageHarness h(stage);
  h.Watch<ContactSet>("contacts");
  h.Watch<TactileEvent>("events");
  TactileFrame f =
      PressureFrame(16, 16, kPitch, Round(6.2 * kPitch, 9.4 * kPitch, 1.3, 2 * kPitch));
  h.Feed("frames", f, 1000);
  f.layout = TactileLayout::kCylinder;
  f.radius_m = 0.02;
  h.Feed("frames", f, 2000);
  h.ProcessAll();
  const auto sets = h.Drain<ContactSet>("contacts");
  ASSERT_EQ(sets.size(), 2u);
  EXPECT_EQ(sets[0].origin_ns, 1000);
  EXPECT_EQ(sets[0].payload.sensor_id, 7u);
  ASSERT_EQ(sets[0].payload.count, 1);
  EXPECT_NEAR(sets[0].payload.contacts[0].x_m, 6.2 * kPitch, 0.05 * kPitch);
  EXPECT_NEAR(sets[0].payload.contacts[0].force_n, 1.3, 3e-3);
  EXPECT_EQ(sets[0].payload.contacts[0].phi_rad, 0);
  EXPECT_NEAR(sets[1].payload.contacts[0].phi_rad, (6.2 - 7.5) * kPitch / 0.02, 0.01);
  const auto events = h.Drain<TactileEvent>("events");
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[1].payload.kind, TactileEvent::Kind::kContactMade);
  EXPECT_EQ(events[1].payload.sensor_id, 7u);
  EXPECT_EQ(events[1].origin_ns, 1000);
}

TEST(ContactFeaturesStage, CountsAndSkipsBadFrames) {
  ContactFeatures stage(Exact());
  testing::StageHarness h(stage);
  h.Watch<ContactSet>("contacts");
  const TactileFrame good = PressureFrame(8, 8, kPitch, Round(4 * kPitch, 4 * kPitch, 1, 0.01));
  TactileFrame raw = good;
  raw.unit = TactileUnit::kRawCounts;  // not calibrated
  TactileFrame nan = good;
  nan.values[3] = std::nanf("");
  TactileFrame cylinder = good;
  cylinder.layout = TactileLayout::kCylinder;  // without a radius
  TactileFrame huge = good;
  huge.rows = 64;
  huge.cols = 64;
  for (const TactileFrame& f : {good, raw, nan, cylinder, huge, good}) h.Feed("frames", f);
  h.ProcessAll();
  EXPECT_EQ(h.Drain<ContactSet>("contacts").size(), 2u);
  EXPECT_EQ(stage.metrics().bad_inputs.Get(), 4u);
}

TEST(ContactFeaturesStage, ParamsAreValidatedAndTheCatalogKnowsIt) {
  ContactFeaturesParams p;
  EXPECT_NO_THROW(ValidateParams(p));
  p.connectivity = 6;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "connectivity", "connectivity = 6: must be 4 or 8");
  p = {};
  p.hysteresis_ratio = 1.5;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "hysteresis_ratio",
                      "hysteresis_ratio = 1.5: must be finite and <= 1");
  p = {};
  p.hysteresis_ratio = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "hysteresis_ratio",
                      "hysteresis_ratio = 0: must be finite and > 0");
  p = {};
  p.window_frames = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "window_frames", "window_frames = 0: must be in [1, 256]");
  p = {};
  p.threshold_pa = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "threshold_pa",
                      "threshold_pa = -1: must be finite and >= 0 Pa");
  p = {};
  p.noise_frames = 1'000'001;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "noise_frames", "must be in [0, 1000000]");
  p = {};
  p.noise_k = std::nan("");
  EXPECT_CONFIG_ERROR(ValidateParams(p), "noise_k", "must be finite and >= 0");
  p = {};
  p.fit_min_eccentricity = 1.1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "fit_min_eccentricity", "must be in [0, 1]");
  ASSERT_NE(BuiltinCatalog().Find("ContactFeatures"), nullptr);
  EXPECT_EQ(BuiltinCatalog().Find("ContactFeatures")->ports.size(), 3u);
}

}  // namespace
}  // namespace vtp
