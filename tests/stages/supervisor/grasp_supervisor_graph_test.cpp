// The supervisor behind two simulated fingers as a graph under `clock: simulated`:
// TactileSim → TaxelCalibration → ContactFeatures → ShearSlip per finger →
// GraspSupervisor → Record. Open loop (the sims press with a fixed force profile and no
// plant moves), so it checks the wiring and that phase changes and commands are logged,
// not the control.

#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "pipeline/config_error.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "record/log_reader.h"
#include "stages/builtin_catalog.h"
#include "tests/testing/temp_path.h"
#include "vtp/grasp.pb.h"

namespace vtp {
namespace {

std::string Finger(const std::string& side, int sensor_id) {
  std::ostringstream g;
  g << "  " << side << "_array:\n"
    << "    kind: TactileSim\n"
    << "    params: {rows: 16, cols: 16, pitch_m: 0.005, rate_hz: 250, seed: " << 3 + sensor_id
    << ", sensor_id: " << sensor_id << ",\n"
    << "             peak_force_n: 1.2, motion: stick_slip, ramp_s: 0.2, onset_s: 1.0,\n"
    << "             speed_m_s: 0.02, distance_m: 0.01}\n"
    << "  " << side << "_calib:\n"
    << "    kind: TaxelCalibration\n"
    << "    params: {gain_pa_per_count: 10, tare_frames: 10, crosstalk_ratio: 0.03}\n"
    << "  " << side << "_contacts: {kind: ContactFeatures, params: {threshold_pa: 150}}\n"
    << "  " << side << "_slip: {kind: ShearSlip}\n";
  return g.str();
}

std::string Connections(const std::string& side) {
  return "  - {from: " + side + "_array.frames, to: " + side +
         "_calib.raw, capacity: 64, overflow: block}\n"
         "  - {from: " +
         side + "_calib.frames, to: " + side +
         "_contacts.frames, capacity: 64}\n"
         "  - {from: " +
         side + "_contacts.contacts, to: " + side + "_slip.features, capacity: 64}\n";
}

TEST(GraspSupervisorGraph, PhaseEventsAndCommandsAreRecorded) {
  const std::string log_path = testing::TempPath("grasp.vtlog");
  const std::string yaml =
      "name: grasp_open_loop\n"
      "clock: simulated\n"
      "stages:\n" +
      Finger("left", 0) + Finger("right", 1) +
      "  supervisor:\n"
      "    kind: GraspSupervisor\n"
      "    params: {mode: grasp, desired_force_n: 1.2, two_finger_force_n: 1.2,\n"
      "             force_tolerance: 0.15, settle_s: 0.1, finger1_sensor_id: 0,\n"
      "             finger2_sensor_id: 1}\n"
      "  rec:\n"
      "    kind: Record\n"
      "    params: {path: \"" +
      log_path +
      "\", streams: [supervisor.phase_events, supervisor.gripper, supervisor.state],\n"
      "             types: [PhaseEvent, GripperCommand, FusionState]}\n"
      "connections:\n" +
      Connections("left") + Connections("right") +
      "  - {from: left_slip.contacts, to: supervisor.contacts1, capacity: 64}\n"
      "  - {from: right_slip.contacts, to: supervisor.contacts2}\n"
      "  - {from: left_slip.events, to: supervisor.events, capacity: 64}\n"
      "  - {from: supervisor.phase_events, to: rec.supervisor.phase_events, capacity: 64}\n"
      "  - {from: supervisor.gripper, to: rec.supervisor.gripper, capacity: 64}\n"
      "  - {from: supervisor.state, to: rec.supervisor.state, capacity: 64}\n";
  std::unique_ptr<Graph> graph;
  try {
    graph = Graph::FromText(yaml, "grasp_open_loop.yaml", BuiltinCatalog());
  } catch (const ConfigError& e) {
    FAIL() << e.what();
  }
  constexpr std::int64_t kFrames = 250 * 2;
  Executor executor(*graph, RunOptions{0, kFrames, false, 32});
  executor.Start();
  ASSERT_TRUE(executor.WaitFor(60'000'000'000)) << "the run did not end";
  executor.Join();
  ASSERT_FALSE(executor.failure())
      << executor.failure()->stage << ": " << executor.failure()->message;

  auto reader = record::LogReader::Open(log_path);
  std::map<std::string, std::vector<std::string>> streams;
  record::LogRecord r;
  while (reader->Next(r)) {
    const record::ChannelInfo* c = reader->header().FindChannel(r.channel);
    ASSERT_NE(c, nullptr);
    streams[c->stream].push_back(std::string(r.payload));
  }
  EXPECT_TRUE(reader->damage().empty());
  // One command and one state per finger-1 frame that reached the supervisor.
  EXPECT_GT(streams["supervisor.gripper"].size(), 400u);
  EXPECT_EQ(streams["supervisor.gripper"].size(), streams["supervisor.state"].size());
  std::vector<v1::FusionPhase> phases;
  for (const std::string& bytes : streams["supervisor.phase_events"]) {
    v1::PhaseEvent e;
    ASSERT_TRUE(e.ParseFromString(bytes));
    phases.push_back(e.to());
    std::printf("phase %d at %.3f s: %s\n", static_cast<int>(e.to()), e.time_ns() * 1e-9,
                e.reason().c_str());
  }
  // The press ramps both arrays to 1.2 N: make contact → reorient (flat: φ = 0) →
  // two-finger contact → grasp force → maintain.
  const std::vector<v1::FusionPhase> expected = {
      v1::FUSION_PHASE_MAKE_CONTACT, v1::FUSION_PHASE_REORIENT, v1::FUSION_PHASE_TWO_FINGER_CONTACT,
      v1::FUSION_PHASE_GRASP_FORCE, v1::FUSION_PHASE_MAINTAIN};
  EXPECT_EQ(phases, expected);
  std::remove(log_path.c_str());
}

}  // namespace
}  // namespace vtp
