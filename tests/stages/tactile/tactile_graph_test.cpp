// The whole tactile chain as a graph under `clock: simulated`: TactileSim → TaxelCalibration
// → ContactFeatures → ShearSlip → ContactSink, loaded from YAML text and run by the
// Executor. The sink receives contacts and slip events, and two runs with the same seed
// are bit-identical.

#include <gtest/gtest.h>

#include <memory>
#include <sstream>
#include <string>

#include "pipeline/config_error.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "stages/builtin_catalog.h"
#include "stages/io/contact_sink.h"

namespace vtp {
namespace {

std::string ChainGraph(std::int64_t seed) {
  std::ostringstream g;
  g << "name: tactile_chain\n"
       "clock: simulated\n"
       "groups: {sensor: {wait: spin_then_park}, tactile: {wait: park}}\n"
       "stages:\n"
       "  left_array:\n"
       "    kind: TactileSim\n"
       "    group: sensor\n"
       "    params: {rows: 16, cols: 16, pitch_m: 0.005, rate_hz: 1900, seed: "
    << seed
    << ",\n"
       "             peak_force_n: 1.2, motion: stick_slip, ramp_s: 0.2, onset_s: 0.5,\n"
       "             speed_m_s: 0.02, distance_m: 0.02}\n"
       "  left_calib:\n"
       "    kind: TaxelCalibration\n"
       "    group: tactile\n"
       "    params: {gain_pa_per_count: 10, tare_frames: 10, crosstalk_ratio: 0.03}\n"
       "  left_contacts:\n"
       "    kind: ContactFeatures\n"
       "    group: tactile\n"
       "    params: {threshold_pa: 150}\n"
       "  left_slip:\n"
       "    kind: ShearSlip\n"
       "    group: tactile\n"
       "  left_sink:\n"
       "    kind: ContactSink\n"
       "    group: tactile\n"
       "connections:\n"
       "  - {from: left_array.frames, to: left_calib.raw, capacity: 64, overflow: block}\n"
       "  - {from: left_calib.frames, to: left_contacts.frames, capacity: 64}\n"
       "  - {from: left_contacts.contacts, to: left_slip.features, capacity: 64}\n"
       "  - {from: left_slip.contacts, to: left_sink.contacts, capacity: 64}\n"
       "  - {from: left_slip.events, to: left_sink.events, capacity: 64}\n";
  return g.str();
}

struct Outcome {
  std::uint64_t checksum = 0;
  std::uint64_t sets = 0;
  std::uint64_t with_contact = 0;
  std::uint64_t events = 0;
  std::uint64_t slip_starts = 0;
};

Outcome RunChain(std::int64_t seed, std::int64_t frames) {
  std::unique_ptr<Graph> graph;
  try {
    graph = Graph::FromText(ChainGraph(seed), "tactile_chain.yaml", BuiltinCatalog());
  } catch (const ConfigError& e) {
    ADD_FAILURE() << e.what();
    return {};
  }
  Executor executor(*graph, RunOptions{0, frames, false, 32});
  executor.Start();
  if (!executor.WaitFor(60'000'000'000)) {
    ADD_FAILURE() << "the run did not end";
    executor.RequestStop();
  }
  executor.Join();
  EXPECT_FALSE(executor.failure())
      << executor.failure()->stage << ": " << executor.failure()->message;
  const auto& sink = *static_cast<const ContactSink*>(graph->FindStage("left_sink"));
  return {sink.checksum(), sink.contact_sets(), sink.sets_with_contact(), sink.events_received(),
          sink.slip_starts()};
}

TEST(TactileGraph, ChainDeliversContactsAndSlip) {
  constexpr std::int64_t kFrames = 2000;  // 1.05 s: the press, then slip from 0.5 s
  const Outcome o = RunChain(5, kFrames);
  EXPECT_EQ(o.sets, static_cast<std::uint64_t>(kFrames - 10));  // less the tare
  EXPECT_GT(o.with_contact, o.sets * 3 / 4);
  EXPECT_GE(o.slip_starts, 1u);
  EXPECT_GE(o.events, 1u);
}

TEST(TactileGraph, SameSeedBitIdentical) {
  const Outcome a = RunChain(9, 1500);
  const Outcome b = RunChain(9, 1500);
  EXPECT_EQ(a.sets, b.sets);
  EXPECT_EQ(a.events, b.events);
  EXPECT_EQ(a.checksum, b.checksum);
  const Outcome c = RunChain(10, 1500);
  EXPECT_NE(a.checksum, c.checksum);
}

}  // namespace
}  // namespace vtp
