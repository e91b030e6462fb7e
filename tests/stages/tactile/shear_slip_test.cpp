#include "stages/tactile/shear_slip.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "pipeline/config_error.h"
#include "pipeline/graph.h"
#include "stages/builtin_catalog.h"
#include "stages/tactile/contact_blob.h"
#include "stages/tactile/contact_features.h"
#include "tests/testing/expect_config_error.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

constexpr double kRateHz = 1900;

/// Stamp of frame k at 1.9 kHz (not a whole number of nanoseconds per frame).
std::int64_t StampNs(int k) { return std::llround(k * 1e9 / kRateHz); }

ContactSet::Contact At(double x_m, double y_m, double force_n) {
  ContactSet::Contact c;
  c.x_m = x_m;
  c.y_m = y_m;
  c.force_n = force_n;
  return c;
}

ContactSet Set(std::initializer_list<ContactSet::Contact> contacts) {
  ContactSet s;
  for (const ContactSet::Contact& c : contacts) s.contacts[static_cast<std::size_t>(s.count++)] = c;
  return s;
}

struct Step {
  ContactSet out;
  ShearSlipEventBuffer events;
};

Step Track(ShearSlipTracker& t, const ContactSet& in, std::int64_t t_ns) {
  Step s;
  EXPECT_EQ(t.Update(in, t_ns, s.out, s.events), ShearSlipTracker::Result::kOk);
  return s;
}

int Count(const ShearSlipEventBuffer& events, TactileEvent::Kind kind) {
  int n = 0;
  for (const TactileEvent& e : events.view()) n += e.kind == kind;
  return n;
}

TEST(ShearSlipTracker, IdsFollowSlidingContactsNotTheirOrder) {
  ShearSlipTracker tracker({});
  for (int k = 0; k < 1900; ++k) {
    const double s = 0.05 * k / kRateHz;  // 50 mm/s: 26 µm per frame
    // Forces cross at k = 950, so "largest first" swaps the order of the two.
    const double fa = 1.0 + 0.5 * (950 - k) / 950.0, fb = 1.0;
    ContactSet::Contact a = At(0.01 + s, 0.02, fa), b = At(0.01 + s, 0.05, fb);
    const Step step = Track(tracker, fa >= fb ? Set({a, b}) : Set({b, a}), StampNs(k));
    ASSERT_EQ(step.out.count, 2);
    for (const ContactSet::Contact& c : {step.out.contacts[0], step.out.contacts[1]}) {
      EXPECT_EQ(c.id, c.y_m < 0.03 ? 1 : 2) << k;
      EXPECT_NEAR(c.shear_x_m, s, 1e-12);
    }
  }
}

TEST(ShearSlipTracker, ShearAndVelocityOfAConstantVelocitySlideFromStamps) {
  ShearSlipParams p;
  p.velocity_frames = 10;
  ShearSlipTracker tracker(p);
  std::mt19937 rng(2);
  std::uniform_int_distribution<int> jitter_ns(-80'000, 80'000);  // frames not on time
  const double vx = 0.012, vy = -0.007, x0 = 0.03, y0 = 0.04;
  std::int64_t t0 = 0;
  for (int k = 0; k < 200; ++k) {
    const std::int64_t t = StampNs(k) + (k > 0 ? jitter_ns(rng) : 0);
    if (k == 0) t0 = t;
    const double dt = static_cast<double>(t - t0) * 1e-9;
    const Step step = Track(tracker, Set({At(x0 + vx * dt, y0 + vy * dt, 1.0)}), t);
    const ContactSet::Contact& c = step.out.contacts[0];
    EXPECT_NEAR(c.shear_x_m, vx * dt, 1e-12);
    EXPECT_NEAR(c.shear_y_m, vy * dt, 1e-12);
    if (k >= 1) {  // least squares is exact on a line, with or without jitter
      EXPECT_NEAR(c.velocity_x_m_s, vx, 1e-7 * std::fabs(vx)) << k;
      EXPECT_NEAR(c.velocity_y_m_s, vy, 1e-7 * std::fabs(vy)) << k;
    }
  }
}

/// Slip detection delay (s) after the onset of a 20 mm/s slide from a noisy stick; -1
/// when never detected. Also returns when the slip ended after the slide stopped.
double SlipDelay(std::uint32_t seed, double& end_delay_s, int& false_starts) {
  ShearSlipTracker tracker({});
  std::mt19937 rng(seed);
  // 8.5 µm per axis and frame: the centroid noise of the static-hold test below (TactileSim's
  // taxel noise, 16 × 16 at 5 mm, 1.2 N).
  std::normal_distribution<double> noise(0, 8.5e-6);  // 3 µm centroid noise per frame
  const double angle = std::uniform_real_distribution<double>(0, 2 * M_PI)(rng);
  const int onset = 600 + static_cast<int>(rng() % 20), stop = onset + 400;
  const double speed = 0.020;  // 2.6 × the 7.6 mm/s that dr means at 1.9 kHz
  double x = 0.04, y = 0.04, delay = -1;
  end_delay_s = -1;
  false_starts = 0;
  for (int k = 0; k < stop + 300; ++k) {
    if (k > onset && k <= stop) {
      x += speed * std::cos(angle) / kRateHz;
      y += speed * std::sin(angle) / kRateHz;
    }
    const Step step = Track(tracker, Set({At(x + noise(rng), y + noise(rng), 1.2)}), StampNs(k));
    const double t = (StampNs(k) - StampNs(onset)) * 1e-9;
    if (Count(step.events, TactileEvent::Kind::kSlipStarted) > 0) {
      if (k <= onset) {
        ++false_starts;
      } else if (delay < 0) {
        delay = t;
      }
    }
    if (Count(step.events, TactileEvent::Kind::kSlipEnded) > 0 && k > stop && end_delay_s < 0) {
      end_delay_s = (StampNs(k) - StampNs(stop)) * 1e-9;
    }
  }
  return delay;
}

TEST(ShearSlipTracker, DetectsSlipOnsetWithinFiveMilliseconds) {
  double worst = 0, worst_end = 0;
  for (std::uint32_t seed = 1; seed <= 100; ++seed) {
    double end = 0;
    int false_starts = 0;
    const double delay = SlipDelay(seed, end, false_starts);
    EXPECT_EQ(false_starts, 0) << seed;
    ASSERT_GT(delay, 0) << seed;
    ASSERT_GT(end, 0) << seed;
    worst = std::max(worst, delay);
    worst_end = std::max(worst_end, end);
  }
  std::printf(
      "20 mm/s slip at 1.9 kHz: flagged within %.2f ms of onset (worst of 100), "
      "cleared within %.2f ms of the stop\n",
      worst * 1e3, worst_end * 1e3);
  EXPECT_LE(worst, 0.005);
  EXPECT_LE(worst_end, 0.02);
}

/// Fast Gaussian noise for long runs: a table of samples read from random offsets.
class NoiseTable {
 public:
  explicit NoiseTable(std::uint32_t seed) : table_(1 << 16) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> n(0, 1);
    for (float& v : table_) v = n(rng);
  }
  /// Adds std_pa × noise to each value.
  void Add(std::span<float> values, float std_pa) {
    state_ ^= state_ << 13;
    state_ ^= state_ >> 7;
    state_ ^= state_ << 17;
    const std::size_t offset = state_ & 0xffff;
    for (std::size_t i = 0; i < values.size(); ++i) {
      values[i] += std_pa * table_[(offset + i) & 0xffff];
    }
  }

 private:
  std::vector<float> table_;
  std::uint64_t state_ = 0x9e3779b97f4a7c15ULL;
};

TEST(ShearSlipTracker, NoFalseSlipInSixtySecondsOfStaticHoldWithRealisticNoise) {
  // The 16 × 16, 5 mm array of the visuo-tactile paper at 1.9 kHz, with TactileSim's
  // noise (2 counts at 4000 counts/N on a 25 mm² taxel: 20 Pa), holding 1.2 N through a
  // sphere's 8 mm contact. 0.1 s at rest (the noise estimate), a 0.1 s press, 60 s hold.
  const int rows = 16, cols = 16;
  const double pitch = 0.005;
  std::vector<float> shape(rows * cols, 0.0f), frame(rows * cols);
  AddHertzBlob({0.0372, 0.0411, 1.0, 0.008, 0.008, 0}, rows, cols, pitch, shape);
  ContactFeatureExtractor features(ContactFeaturesParams{}, rows * cols);
  ShearSlipTracker tracker({});
  NoiseTable noise(9);
  const int rest = 190, press = 190, frames = rest + press + 60 * 1900;
  int slips = 0, touching = 0;
  double max_step_m = 0, sum_x = 0, sum_x2 = 0;
  int hold_samples = 0;
  ContactSet set, out;
  ContactEventBuffer feature_events;
  ShearSlipEventBuffer events;
  for (int k = 0; k < frames; ++k) {
    const double force = k < rest ? 0 : 1.2 * std::min(1.0, (k - rest) / double(press));
    for (int i = 0; i < rows * cols; ++i) {
      frame[static_cast<std::size_t>(i)] =
          static_cast<float>(force) * shape[static_cast<std::size_t>(i)];
    }
    noise.Add(frame, 20.0f);
    ASSERT_EQ(features.Update({rows, cols, pitch, frame}, 0, set, feature_events),
              ContactFeatureExtractor::Result::kOk);
    ASSERT_EQ(tracker.Update(set, StampNs(k), out, events), ShearSlipTracker::Result::kOk);
    slips += Count(events, TactileEvent::Kind::kSlipStarted);
    if (k >= rest + press) {
      touching += (tracker.flags() & kFlagTouch) != 0;
      ASSERT_EQ(out.count, 1) << k;
      const ContactSet::Contact& c = out.contacts[0];
      max_step_m = std::max(max_step_m, std::hypot(c.velocity_x_m_s, c.velocity_y_m_s) / kRateHz);
      sum_x += c.x_m;
      sum_x2 += c.x_m * c.x_m;
      ++hold_samples;
    }
  }
  const double mean = sum_x / hold_samples;
  const double centroid_std = std::sqrt(sum_x2 / hold_samples - mean * mean);
  std::printf(
      "static hold: noise σ %.1f Pa, centroid σ %.2f µm, largest step %.2f µm "
      "(dr 4 µm)\n",
      features.noise_std_pa(), centroid_std * 1e6, max_step_m * 1e6);
  EXPECT_NEAR(features.noise_std_pa(), 20, 1);
  EXPECT_EQ(touching, hold_samples);
  EXPECT_EQ(slips, 0);
  EXPECT_LT(max_step_m, 0.004e-3);
}

TEST(ShearSlipTracker, OverFlagWithHysteresis) {
  ShearSlipTracker tracker({});
  int overs = 0, k = 0;
  std::vector<double> forces;
  for (int i = 0; i <= 100; ++i) forces.push_back(1.0 + i * 0.01);       // up to 2.0 N
  for (int i = 0; i < 10; ++i) forces.push_back(1.77 + 0.02 * (i % 2));  // hover 1.77..1.79
  for (int i = 0; i <= 100; ++i) forces.push_back(2.0 - i * 0.01);       // down to 1.0 N
  for (const double f : forces) {
    const Step step = Track(tracker, Set({At(0.02, 0.02, f)}), StampNs(k++));
    const int n = Count(step.events, TactileEvent::Kind::kOver);
    overs += n;
    if (n > 0) {
      EXPECT_GT(f, 1.8);
      EXPECT_NE(step.events[0].flags & kFlagOver, 0u);
      EXPECT_NEAR(step.events[0].force_n, f, 1e-12);
    }
    const bool over = (tracker.flags() & kFlagOver) != 0;
    if (f > 1.8) {
      EXPECT_TRUE(over) << f;
    }
    if (f < 1.75) {
      EXPECT_FALSE(over) << f;
    }
  }
  EXPECT_EQ(overs, 1);
}

TEST(ShearSlipTracker, StiffnessFromTheForceIncrementWithinDeltaT) {
  for (const double rise_n : {0.05, 0.3}) {
    ShearSlipTracker tracker({});
    std::int32_t id = 0;
    for (int k = 0; k <= 400; ++k) {
      const double t = k / kRateHz;  // touch at 0.6 N, then the force rises linearly
      const Step step = Track(tracker, Set({At(0.02, 0.02, 0.6 + rise_n * t / 0.1)}), StampNs(k));
      id = step.out.contacts[0].id;
      if (t < 0.0999) {
        EXPECT_EQ(tracker.stiffness(id), StiffnessClass::kUnknown) << k;
      }
    }
    EXPECT_EQ(tracker.stiffness(id), rise_n < 0.08 ? StiffnessClass::kSoft : StiffnessClass::kHard)
        << rise_n;
  }
}

TEST(ShearSlipTracker, TouchAndSearchFlagsAndNoSlipWithoutTouch) {
  ShearSlipTracker tracker({});
  EXPECT_EQ(tracker.flags(), kFlagSearch);
  int slips = 0;
  for (int k = 0; k < 500; ++k) {  // a light contact sliding fast
    const Step step = Track(tracker, Set({At(0.02 + 0.05 * k / kRateHz, 0.02, 0.3)}), StampNs(k));
    slips += Count(step.events, TactileEvent::Kind::kSlipStarted);
    EXPECT_EQ(tracker.flags(), kFlagSearch);
  }
  EXPECT_EQ(slips, 0);
  // Pressed harder, the same slide is a slip; TOUCH and SLIP both set.
  for (int k = 500; k < 520; ++k) {
    const Step step = Track(tracker, Set({At(0.02 + 0.05 * k / kRateHz, 0.02, 1.0)}), StampNs(k));
    slips += Count(step.events, TactileEvent::Kind::kSlipStarted);
  }
  EXPECT_EQ(slips, 1);
  EXPECT_EQ(tracker.flags(), kFlagTouch | kFlagSlip);
}

TEST(ShearSlipTracker, NoSlipWhileAPressRampsUpAndTheCentroidJumps) {
  // A press ramping to 1.2 N in 0.1 s (12 N/s, as TactileSim's ramp) while taxels join
  // the rim: every 10th frame the centroid jumps 60 µm, 1.5 dr per frame on average. Slip
  // starts wait for the load to settle; the same jumps on a steady load are a slip.
  ShearSlipTracker tracker({});
  int slips = 0, k = 0;
  for (; k < 190; ++k) {
    const double f = 1.2 * (k + 1) / 190.0;
    const double x = 0.02 + 60e-6 * (k / 10);
    slips += Count(Track(tracker, Set({At(x, 0.02, f)}), StampNs(k)).events,
                   TactileEvent::Kind::kSlipStarted);
  }
  EXPECT_EQ(slips, 0);
  EXPECT_NE(tracker.flags() & kFlagTouch, 0u);
  for (; k < 400; ++k) {
    const double x = 0.02 + 60e-6 * (k / 10);
    slips += Count(Track(tracker, Set({At(x, 0.02, 1.2)}), StampNs(k)).events,
                   TactileEvent::Kind::kSlipStarted);
  }
  EXPECT_EQ(slips, 1);

  ShearSlipParams no_gate;
  no_gate.slip_max_load_rate_per_s = 0;
  ShearSlipTracker ungated(no_gate);
  slips = 0;
  for (k = 0; k < 190; ++k) {
    const double x = 0.02 + 60e-6 * (k / 10);
    slips += Count(Track(ungated, Set({At(x, 0.02, 1.2 * (k + 1) / 190.0)}), StampNs(k)).events,
                   TactileEvent::Kind::kSlipStarted);
  }
  EXPECT_GE(slips, 1);
}

TEST(ShearSlipTracker, AJumpBeyondTheGateStartsANewTrackAndEndsTheSlip) {
  ShearSlipTracker tracker({});
  int k = 0;
  for (; k < 40; ++k) Track(tracker, Set({At(0.02 + 0.05 * k / kRateHz, 0.02, 1.0)}), StampNs(k));
  ASSERT_NE(tracker.flags() & kFlagSlip, 0u);
  const Step step = Track(tracker, Set({At(0.04, 0.04, 1.0)}), StampNs(k));
  EXPECT_EQ(step.out.contacts[0].id, 2);
  EXPECT_EQ(step.out.contacts[0].shear_x_m, 0);
  ASSERT_EQ(step.events.size(), 1);
  EXPECT_EQ(step.events[0].kind, TactileEvent::Kind::kSlipEnded);
  EXPECT_EQ(step.events[0].contact_id, 1);
  EXPECT_EQ(step.events[0].flags, kFlagTouch);
}

TEST(ShearSlipTracker, RejectsStaleStampsAndNonFiniteContacts) {
  ShearSlipTracker tracker({});
  ContactSet out;
  ShearSlipEventBuffer events;
  EXPECT_EQ(tracker.Update(Set({At(0.02, 0.02, 1)}), 1000, out, events),
            ShearSlipTracker::Result::kOk);
  EXPECT_EQ(tracker.Update(Set({At(0.02, 0.02, 1)}), 1000, out, events),
            ShearSlipTracker::Result::kStaleTime);
  EXPECT_EQ(tracker.Update(Set({At(NAN, 0.02, 1)}), 2000, out, events),
            ShearSlipTracker::Result::kBadContact);
  ContactSet too_many;
  too_many.count = ContactSet::kMaxContacts + 1;
  EXPECT_EQ(tracker.Update(too_many, 3000, out, events), ShearSlipTracker::Result::kBadContact);
}

// ---- the stage --------------------------------------------------------------------------

TEST(ShearSlipStage, TracksMessagesByTheirOriginStamps) {
  ShearSlip stage({});
  testing::StageHarness h(stage);
  h.Watch<ContactSet>("contacts");
  h.Watch<TactileEvent>("events");
  for (int k = 0; k < 30; ++k) {
    ContactSet s = Set({At(0.02 + 0.03 * k / kRateHz, 0.02, 1.0)});
    s.sensor_id = 3;
    h.Feed("features", s, StampNs(k));
  }
  h.Feed("features", Set({At(0.02, 0.02, 1.0)}), StampNs(10));  // stale: counted, skipped
  h.ProcessAll();
  const auto sets = h.Drain<ContactSet>("contacts");
  ASSERT_EQ(sets.size(), 30u);
  EXPECT_EQ(sets[29].origin_ns, StampNs(29));
  EXPECT_EQ(sets[29].payload.sensor_id, 3u);
  EXPECT_EQ(sets[29].payload.contacts[0].id, 1);
  EXPECT_NEAR(sets[29].payload.contacts[0].velocity_x_m_s, 0.03, 1e-9);
  EXPECT_NEAR(sets[29].payload.contacts[0].shear_x_m, 0.03 * 29 / kRateHz, 1e-12);
  const auto events = h.Drain<TactileEvent>("events");
  ASSERT_EQ(events.size(), 1u);  // 30 mm/s is above 7.6 mm/s: a slip
  EXPECT_EQ(events[0].payload.kind, TactileEvent::Kind::kSlipStarted);
  EXPECT_EQ(events[0].payload.sensor_id, 3u);
  EXPECT_EQ(events[0].payload.flags, kFlagTouch | kFlagSlip);
  EXPECT_EQ(stage.metrics().bad_inputs.Get(), 1u);
}

TEST(ShearSlipStage, ParamsAreValidatedAndTheCatalogKnowsIt) {
  ShearSlipParams p;
  p.over_force_n = 0.4;  // below touch
  EXPECT_CONFIG_ERROR(ValidateParams(p), "over_force_n",
                      "must be finite and > touch_force_n (0.5)");
  p = {};
  p.velocity_frames = 1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "velocity_frames",
                      "velocity_frames = 1: must be in [2, 64]");
  p = {};
  p.slip_dr_m = 0;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "slip_dr_m", "slip_dr_m = 0: must be finite and > 0 m");
  p = {};
  p.force_hysteresis_n = 2;  // every broken rule is reported, the first one names the field
  p.gate_m = -1;
  EXPECT_CONFIG_ERROR(ValidateParams(p), "gate_m",
                      "gate_m = -1: must be finite and > 0 m; force_hysteresis_n = 2: must be "
                      "below over_force_n - touch_force_n");
  EXPECT_CONFIG_ERROR(ShearSlipTracker tracker(p), "gate_m", "gate_m = -1");
  const KindInfo* kind = BuiltinCatalog().Find("ShearSlip");
  ASSERT_NE(kind, nullptr);
  EXPECT_EQ(kind->ports.size(), 3u);
}

TEST(ShearSlipStage, ChainsAfterContactFeaturesInAGraphFile) {
  // The parameter snippets of both headers, wired as a graph would wire them.
  const std::string yaml = R"(
name: tactile_chain
clock: simulated
stages:
  left_array: {kind: TactileSim, params: {rows: 16, cols: 16, pitch_m: 0.005, rate_hz: 1900}}
  left_contacts:
    kind: ContactFeatures
    params: {threshold_pa: 50, noise_frames: 100, noise_k: 6, hysteresis_ratio: 0.5,
             connectivity: 8, window_frames: 1}
  left_slip:
    kind: ShearSlip
    params: {gate_m: 0.005, velocity_frames: 16, slip_dr_m: 4.0e-6, slip_step_s: 0,
             touch_force_n: 0.5, over_force_n: 1.8}
connections:
  - {from: left_array.frames, to: left_contacts.frames, capacity: 64}
  - {from: left_contacts.contacts, to: left_slip.features, capacity: 64}
)";
  std::unique_ptr<Graph> graph;
  ASSERT_NO_THROW(graph = Graph::FromText(yaml, "chain.yaml", BuiltinCatalog()));
  EXPECT_NE(graph->FindStage("left_slip"), nullptr);
  // A wrong parameter is a load error naming it.
  const std::string bad = yaml.substr(0, yaml.find("gate_m: 0.005")) + "gate_m: -1" +
                          yaml.substr(yaml.find("gate_m: 0.005") + 13);
  EXPECT_THROW(Graph::FromText(bad, "chain.yaml", BuiltinCatalog()), GraphError);
}

}  // namespace
}  // namespace vtp
