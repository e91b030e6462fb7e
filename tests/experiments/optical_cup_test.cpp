// graphs/seed_optical_cup.yaml, the optical paper's experiment: a 4 g paper cup grasped,
// lifted, and filled with 60, 80 and 20 mL of water at 40, 55 and 70 s. Acceptance: the
// cup is lifted and never dropped, never crushed, slips after the pours are detected and
// corrected by re-push, and the grasp force stays below F_H unless a slip needs more.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>

#include "tests/experiments/experiment_run.h"

namespace vtp {
namespace {

using testing::ExperimentRun;
using testing::RunExperiment;

constexpr double kOverForceN = 1.8;  // F_H of the graph

struct CupOutcome {
  bool dropped = false, crushed = false;
  double slide_mm = 0, peak_force_n = 0, final_sum_n = 0, needed_sum_n = 0;
  int slips_holding = 0, slips_80 = 0, slips_20 = 0, repushes = 0;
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
  o.dropped = dropped;
  o.crushed = end.crushed;
  o.slide_mm = 1e3 * (lifted_z - lowest_z);
  o.peak_force_n = peak_force;
  o.final_sum_n = end.contacts[0].normal_force_n + end.contacts[1].normal_force_n;
  o.needed_sum_n = end.object_mass_kg * 9.81 / 0.8;  // μ = 0.8
  o.slips_holding = slips_before;
  o.slips_80 = slips_80;
  o.slips_20 = slips_20;
  o.repushes = repushes;
  return o;
}

void ExpectTheCupHeld(const CupOutcome& o) {
  EXPECT_FALSE(o.dropped);
  EXPECT_FALSE(o.crushed);
  EXPECT_LT(o.slide_mm, 20.0);
  // 80 and 20 mL exceed what the grip carries: slips, each answered by a re-push.
  EXPECT_GE(o.slips_80, 1);
  EXPECT_GE(o.slips_20, 1);
  EXPECT_GE(o.repushes, 2);
  EXPECT_GE(o.final_sum_n, o.needed_sum_n);  // the grip ends able to carry 164 g...
  EXPECT_LT(o.peak_force_n, kOverForceN);    // ...and never went above F_H
}

// With exact pressure arrays (plant `ideal: true`).
TEST(SeedOpticalCup, SlipsAfterThePoursAreCorrectedByRepushWithExactArrays) {
  const CupOutcome o = RunCup({{"plant.ideal", "true"}});
  ExpectTheCupHeld(o);
  EXPECT_EQ(o.slips_holding, 0);  // 4 g and 64 g are carried by the TOUCH grip
}

// The graph as it is, with the arrays' noise, spread, crosstalk, drift and dead taxel.
TEST(SeedOpticalCup, SlipsAfterThePoursAreCorrectedByRepushWithRealisticArrays) {
  const CupOutcome o = RunCup({});
  ExpectTheCupHeld(o);
  // Measured 2 false SLIPs in the 33 s hold before the pours (each a short re-push of
  // ~0.1 s); the bound leaves one spare.
  EXPECT_LE(o.slips_holding, 3);
}

// graphs/seed_optical_cup_sensor.yaml: the optical three-axis sensor itself on each
// finger (PlantOptical images → OpticalThreeAxis → OpticalContacts), the flags from the
// images alone.
TEST(SeedOpticalCup, SlipsAreCorrectedByRepushWithTheOpticalSensorInTheLoop) {
  const CupOutcome o =
      RunCup({}, "graphs/seed_optical_cup_sensor.yaml", "left_contacts", "right_contacts");
  ExpectTheCupHeld(o);
  EXPECT_LE(o.slips_holding, 3);
}

}  // namespace
}  // namespace vtp
