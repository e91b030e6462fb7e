// graphs/seed_optical_cup.yaml, the optical paper's experiment: a 4 g paper cup grasped,
// lifted, and filled with 60, 80 and 20 mL of water at 40, 55 and 70 s. Acceptance: the
// cup is lifted and never dropped, never crushed, slips after the pours are detected and
// corrected by re-push, and the grasp force stays below F_H unless a slip needs more.
// Slip detection is scored against the plant's true slip intervals (the cup's speed
// relative to the tool): precision, recall and latency from the true onset.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "tests/experiments/experiment_run.h"

namespace vtp {
namespace {

using testing::ExperimentRun;
using testing::RunExperiment;

constexpr double kOverForceN = 1.8;  // F_H of the graph
/// The cup slips in the grasp while its speed relative to the tool (the fingers) is above
/// this (PlantTruth: X_TO's translation, differenced over the 4 ms steps). The plant's
/// slides are smooth (the speed ramps up from 0 as the pour outgrows the friction cone),
/// so the onset is where the speed crosses it.
constexpr double kTrueSlipSpeedMS = 1e-3;
/// A SlipStarted counts as detecting a true slip interval if it falls in the interval
/// widened by this on both sides (the arrays see the rim move, the re-push stops it).
constexpr double kMatchSlackS = 0.05;

/// The latency goal is for slips of at least 5 mm/s: the time the slide passes it.
constexpr double kFastSlipSpeedMS = 5e-3;

struct Interval {
  double from_s = 0, to_s = 0;
  double fast_s = -1;  ///< first time above kFastSlipSpeedMS, −1: never
};

/// The cup's speed relative to the tool between two truths (m/s).
double SpeedInTheGraspMS(const PlantTruth& a, const PlantTruth& b) {
  const Eigen::Vector3d pa =
      a.X_WT.rotation.inverse() * (a.X_WO.translation_m - a.X_WT.translation_m);
  const Eigen::Vector3d pb =
      b.X_WT.rotation.inverse() * (b.X_WO.translation_m - b.X_WT.translation_m);
  return (pb - pa).norm() / (b.time_s - a.time_s);
}

/// The cup's largest speed in the grasp over [t_s − window_s, t_s] (m/s).
double PeakSpeedInTheGraspMS(const std::vector<PlantTruth>& truths, double t_s, double window_s) {
  double peak = 0;
  for (std::size_t i = 1; i < truths.size(); ++i) {
    if (truths[i].time_s < t_s - window_s || truths[i].time_s > t_s) continue;
    peak = std::max(peak, SpeedInTheGraspMS(truths[i - 1], truths[i]));
  }
  return peak;
}

/// The plant's true slip intervals after `after_s`: |d p_TO / dt| > kTrueSlipSpeedMS.
std::vector<Interval> TrueSlipIntervals(const std::vector<PlantTruth>& truths, double after_s) {
  std::vector<Interval> out;
  bool slipping = false;
  for (std::size_t i = 1; i < truths.size(); ++i) {
    const PlantTruth &a = truths[i - 1], &b = truths[i];
    if (b.time_s <= after_s) continue;
    const double v = SpeedInTheGraspMS(a, b);
    if (v > kTrueSlipSpeedMS && !slipping) out.push_back({b.time_s, b.time_s});
    if (v > kTrueSlipSpeedMS) out.back().to_s = b.time_s;
    if (v > kFastSlipSpeedMS && out.back().fast_s < 0) out.back().fast_s = b.time_s;
    slipping = v > kTrueSlipSpeedMS;
  }
  return out;
}

/// SlipStarted events against the true intervals: precision over events (either
/// finger), recall over intervals (and over interval × finger), latency of each
/// interval's first detection (either finger) from its true onset.
struct SlipScore {
  int intervals = 0, events = 0, true_events = 0, detected = 0, detected_per_finger = 0;
  double worst_latency_s = 0;
  std::vector<double> latencies_s;
  std::vector<double> fast_latencies_s;  ///< from the 5 mm/s crossing (negative: before it)
  std::vector<double> false_times_s;
  double Precision() const { return events > 0 ? static_cast<double>(true_events) / events : 1; }
  double Recall() const { return intervals > 0 ? static_cast<double>(detected) / intervals : 1; }
};

SlipScore ScoreSlips(const testing::ExperimentProbe& probe, double after_s) {
  SlipScore s;
  const std::vector<Interval> truth = TrueSlipIntervals(probe.truths, after_s);
  s.intervals = static_cast<int>(truth.size());
  std::vector<std::array<double, 2>> first(truth.size(), {-1.0, -1.0});  // per finger
  for (std::size_t k = 0; k < probe.tactile_events.size(); ++k) {
    const TactileEvent& e = probe.tactile_events[k];
    const double t = probe.tactile_event_times_s[k];
    if (e.kind != TactileEvent::Kind::kSlipStarted || t <= after_s) continue;
    ++s.events;
    bool matched = false;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      if (t < truth[i].from_s - kMatchSlackS || t > truth[i].to_s + kMatchSlackS) continue;
      matched = true;
      double& f = first[i][std::min<std::uint32_t>(e.sensor_id, 1)];
      if (f < 0 || t < f) f = t;
    }
    s.true_events += matched;
    if (!matched) s.false_times_s.push_back(t);
  }
  for (std::size_t i = 0; i < truth.size(); ++i) {
    s.detected_per_finger += (first[i][0] >= 0) + (first[i][1] >= 0);
    double t = -1;
    for (const double f : first[i])
      if (f >= 0 && (t < 0 || f < t)) t = f;
    if (t < 0) continue;
    ++s.detected;
    s.latencies_s.push_back(t - truth[i].from_s);
    if (truth[i].fast_s >= 0) s.fast_latencies_s.push_back(t - truth[i].fast_s);
    s.worst_latency_s = std::max(s.worst_latency_s, t - truth[i].from_s);
  }
  std::printf("  true slip intervals (|v_TO| > %.1f mm/s):", 1e3 * kTrueSlipSpeedMS);
  for (std::size_t i = 0; i < truth.size(); ++i)
    std::printf(" %.3f..%.3f s", truth[i].from_s, truth[i].to_s);
  std::printf(
      "\n  SLIP starts %d, on a true slip %d (precision %.3f); intervals detected %d/%d "
      "(recall %.3f), per finger %d/%d; latency from the true onset:",
      s.events, s.true_events, s.Precision(), s.detected, s.intervals, s.Recall(),
      s.detected_per_finger, 2 * s.intervals);
  for (const double l : s.latencies_s) std::printf(" %.0f ms", 1e3 * l);
  std::printf("; from the %.0f mm/s crossing:", 1e3 * kFastSlipSpeedMS);
  for (const double l : s.fast_latencies_s) std::printf(" %.0f ms", 1e3 * l);
  std::printf("; false SLIP starts at (the cup's peak speed in the grasp over the 0.1 s before)");
  for (const double f : s.false_times_s)
    std::printf(" %.3f s (%.2f mm/s)", f, 1e3 * PeakSpeedInTheGraspMS(probe.truths, f, 0.1));
  std::printf("\n");
  return s;
}

struct CupOutcome {
  bool dropped = false, crushed = false;
  double slide_mm = 0, peak_force_n = 0, final_sum_n = 0, needed_sum_n = 0;
  double grip_before_20_n = 0;  ///< both fingers' normal force (truth) as the 20 mL pour starts
  int slips_holding = 0, slips_80 = 0, slips_20 = 0, repushes = 0;
  SlipScore slips;  ///< against the plant's true slip intervals, after the lift
};

/// `events`: the stage whose `events` port carries each finger's SLIP (ShearSlip on the
/// arrays, OpticalContacts on the optical sensor).
CupOutcome RunCup(const std::map<std::string, std::string>& overrides,
                  const std::string& graph = "graphs/seed_optical_cup.yaml",
                  const std::string& events_left = "left_slip",
                  const std::string& events_right = "right_slip") {
  CupOutcome o;
  const ExperimentRun run = RunExperiment(graph, 85, overrides,
                                          {{"plant.truth", "truth"},
                                           {"supervisor.phase_events", "phases"},
                                           {"supervisor.gripper", "command"},
                                           {events_left + ".events", "events_left"},
                                           {events_right + ".events", "events_right"}});
  EXPECT_TRUE(run.failure.empty()) << run.failure;
  if (run.probe == nullptr || run.probe->truths.size() < 20000) {
    ADD_FAILURE() << "the run did not produce 85 s of plant truth";
    return o;
  }
  const auto& probe = *run.probe;
  const PlantTruth& end = probe.truths.back();

  // Truth: lifted, never back on the mount (dropped), never crushed; the slide in the
  // grasp (object height below its height when lifted) stays small.
  double lifted_at = -1, peak_force = 0, lifted_z = 0, lowest_z = 1e9;
  bool dropped = false;
  for (const PlantTruth& t : probe.truths) {
    for (const auto& c : t.contacts) peak_force = std::max(peak_force, c.normal_force_n);
    if (lifted_at < 0 && t.object_state != PlantObjectState::kOnMount) lifted_at = t.time_s;
    if (t.time_s > 6.5) {
      if (lifted_z == 0) lifted_z = t.X_WO.translation_m.z();
      lowest_z = std::min(lowest_z, t.X_WO.translation_m.z());
      dropped |= t.object_state == PlantObjectState::kOnMount;
    }
  }
  // Slips detected (SlipStarted) and re-pushes started, per pour window.
  auto slips_in = [&](double from_s, double to_s) {
    int n = 0;
    for (std::size_t k = 0; k < probe.tactile_events.size(); ++k) {
      const double t = probe.tactile_event_times_s[k];
      n += probe.tactile_events[k].kind == TactileEvent::Kind::kSlipStarted && t >= from_s &&
           t < to_s;
    }
    return n;
  };
  int repushes = 0;
  for (std::size_t i = 1; i < probe.commands.size(); ++i) {
    repushes += probe.commands[i].repush_finger >= 0 && probe.commands[i - 1].repush_finger < 0;
  }
  const int slips_before = slips_in(6.5, 40), slips_60 = slips_in(40, 55),
            slips_80 = slips_in(55, 70), slips_20 = slips_in(70, 85);
  std::printf(
      "optical cup: lifted at %.2f s; end mass %.3f kg; final forces %.3f / %.3f N (truth), "
      "peak %.3f N; slips while holding %d, during the 60/80/20 mL pours %d/%d/%d; re-pushes %d; "
      "slide in the grasp %.1f mm; crushed %d; dropped %d\n",
      lifted_at, end.object_mass_kg, end.contacts[0].normal_force_n, end.contacts[1].normal_force_n,
      peak_force, slips_before, slips_60, slips_80, slips_20, repushes, 1e3 * (lifted_z - lowest_z),
      end.crushed, dropped);
  for (const PhaseEvent& e : probe.phase_events)
    std::printf("  %.3f s: %s (%s)\n", e.time_ns * 1e-9, FusionPhaseName(e.to).data(),
                e.reason.c_str());
  EXPECT_NEAR(lifted_at, 4.0, 0.05);
  o.slips = ScoreSlips(probe, 6.5);
  o.dropped = dropped;
  o.crushed = end.crushed;
  o.slide_mm = 1e3 * (lifted_z - lowest_z);
  o.peak_force_n = peak_force;
  o.final_sum_n = end.contacts[0].normal_force_n + end.contacts[1].normal_force_n;
  o.needed_sum_n = end.object_mass_kg * 9.81 / 0.8;  // μ = 0.8
  for (const PlantTruth& t : probe.truths) {
    if (t.time_s > 70) break;
    o.grip_before_20_n = t.contacts[0].normal_force_n + t.contacts[1].normal_force_n;
  }
  std::printf("  grip as the 20 mL pour starts %.3f N (truth), 164 g needs %.3f N\n",
              o.grip_before_20_n, o.needed_sum_n);
  o.slips_holding = slips_before;
  o.slips_80 = slips_80;
  o.slips_20 = slips_20;
  o.repushes = repushes;
  return o;
}

/// Every true slip interval detected on both fingers, at most `false_slips` SLIP starts
/// with the cup not moving in the grasp, the first detection within `latency_s` of the
/// true onset.
void ExpectSlipsMatchTheTruth(const SlipScore& s, int false_slips, double latency_s,
                              double fast_latency_s) {
  EXPECT_GE(s.intervals, 1);  // the 80 mL pour outgrows the TOUCH grip
  EXPECT_EQ(s.detected, s.intervals);
  EXPECT_EQ(s.detected_per_finger, 2 * s.intervals);
  EXPECT_LE(s.events - s.true_events, false_slips);
  EXPECT_LE(s.worst_latency_s, latency_s);
  // From the time the slide passes 5 mm/s (the goal: <= 5 ms for such slips).
  EXPECT_FALSE(s.fast_latencies_s.empty());
  for (const double l : s.fast_latencies_s) EXPECT_LE(l, fast_latency_s);
}

/// `slide_mm`: the bound on the slide in the grasp (2x the measured, at most 20 mm).
void ExpectTheCupHeld(const CupOutcome& o, double slide_mm) {
  EXPECT_FALSE(o.dropped);
  EXPECT_FALSE(o.crushed);
  EXPECT_LT(o.slide_mm, slide_mm);
  // 80 mL (144 g) exceeds what the TOUCH grip carries (2 × 0.5 N × μ: 82 g): a slip,
  // answered by re-pushes. 20 mL more (164 g) slips again when those left the grip below
  // what 164 g needs (the exact arrays' answers stop at the 80 mL slide sooner).
  EXPECT_GE(o.slips_80, 1);
  if (o.grip_before_20_n < o.needed_sum_n) {
    EXPECT_GE(o.slips_20, 1);
  }
  EXPECT_GE(o.repushes, 1);
  EXPECT_GE(o.final_sum_n, o.needed_sum_n);  // the grip ends able to carry 164 g...
  EXPECT_LT(o.peak_force_n, kOverForceN);    // ...and never went above F_H
}

// With exact pressure arrays (plant `ideal: true`).
TEST(SeedOpticalCup, SlipsAfterThePoursAreCorrectedByRepushWithExactArrays) {
  const CupOutcome o = RunCup({{"plant.ideal", "true"}});
  ExpectTheCupHeld(o, 4.5);       // slid 2.1 mm
  EXPECT_EQ(o.slips_holding, 0);  // 4 g and 64 g are carried by the TOUCH grip
  // Measured: 2 true slips (80 and 20 mL), 4 SLIP starts all on them (precision 1, recall
  // 1), latency 24..48 ms from the 1 mm/s onset (the dr rule's, before the graph took the
  // onset test: 68..104 ms, slide 11.9 mm); the latency bounds are 2x the worst.
  ExpectSlipsMatchTheTruth(o.slips, 0, 0.10, 0.035);  // from 5 mm/s: 16 ms (one reaches it)
}

// The graph as it is, with the arrays' noise, spread, crosstalk, drift and dead taxel.
TEST(SeedOpticalCup, SlipsAfterThePoursAreCorrectedByRepushWithRealisticArrays) {
  const CupOutcome o = RunCup({});
  ExpectTheCupHeld(o, 11.0);  // slid 5.5 mm
  // Measured against the truth: 1 true slip (the 80 mL pour; its re-pushes leave 2.7 N,
  // above the 2.0 N 164 g needs, so the 20 mL pour does not slip), detected on both
  // fingers (recall 1), 72 ms from the 1 mm/s onset, 44 ms from the 5 mm/s crossing;
  // 3 false SLIP starts (precision 2/5) during and after the 80 mL pour (56.50, 57.14,
  // 58.52 s) while the cup stood still in the grasp (0.00 mm/s), each answered by a
  // re-push; none in the 33 s hold (the dr rule's graph: 2 there, 3 false in all). Plant
  // seeds 11-21: 4 false starts in all (this seed's 3), docs/experiments.md. Bounds: the
  // measured false count, 2x the latencies.
  EXPECT_EQ(o.slips_holding, 0);
  ExpectSlipsMatchTheTruth(o.slips, 3, 0.15, 0.09);
}

// graphs/seed_optical_cup_sensor.yaml: the optical three-axis sensor itself on each
// finger (PlantOptical images → OpticalThreeAxis → OpticalContacts), the flags from the
// images alone.
TEST(SeedOpticalCup, SlipsAreCorrectedByRepushWithTheOpticalSensorInTheLoop) {
  const CupOutcome o =
      RunCup({}, "graphs/seed_optical_cup_sensor.yaml", "left_contacts", "right_contacts");
  ExpectTheCupHeld(o, 9.5);  // slid 4.7 mm
  EXPECT_EQ(o.slips_holding, 0);
  // Measured: 7 true slips, 16 SLIP starts all on them (precision 1, recall 1), latency
  // 20..44 ms from the 1 mm/s onset; the latency bound is 2x the worst.
  // From the 5 mm/s crossing -4..0 ms (2 of the 7 slides never reach it): the goal's
  // 5 ms holds for the optical sensor.
  ExpectSlipsMatchTheTruth(o.slips, 0, 0.09, 0.005);
}

}  // namespace
}  // namespace vtp
