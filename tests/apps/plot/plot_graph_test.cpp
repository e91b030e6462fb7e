// `vtpipe plot` on a real recording: the grasp supervisor behind two simulated fingers
// and a tactile servo, run under `clock: simulated` with a `record:` section (so every
// stream's wire type, TactileServoStatus included, is inferred from its port).

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <sstream>
#include <string>

#include "apps/plot/axes.h"
#include "apps/plot/plot_log.h"
#include "pipeline/config_error.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "stages/builtin_catalog.h"
#include "tests/apps/plot/plot_test_util.h"
#include "tests/testing/temp_path.h"

namespace vtp::plot {
namespace {

using testing::CountColour;
using testing::CountNonWhite;
using testing::kLeftOfLegend;
using testing::ReadFigure;

std::string Finger(const std::string& side, int sensor_id) {
  std::ostringstream g;
  g << "  " << side << "_array:\n"
    << "    kind: TactileSim\n"
    << "    params: {rows: 16, cols: 16, pitch_m: 0.005, rate_hz: 250, seed: " << 3 + sensor_id
    << ", sensor_id: " << sensor_id << ",\n"
    << "             peak_force_n: " << (sensor_id == 0 ? 1.2 : 0.9)
    << ", motion: stick_slip, ramp_s: 0.2, onset_s: 1.0,\n"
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
         "_calib.raw, capacity: 64, overflow: block}\n  - {from: " + side +
         "_calib.frames, to: " + side + "_contacts.frames, capacity: 64}\n  - {from: " + side +
         "_contacts.contacts, to: " + side + "_slip.features, capacity: 64}\n";
}

/// Runs the graph for 2 s of simulated time, recording into `log_path`.
void RecordGraspRun(const std::string& log_path) {
  const std::string yaml =
      "name: grasp_plot\nclock: simulated\nstages:\n" + Finger("left", 0) + Finger("right", 1) +
      "  supervisor:\n"
      "    kind: GraspSupervisor\n"
      "    params: {mode: grasp, desired_force_n: 1.2, two_finger_force_n: 0.8,\n"
      "             force_tolerance: 0.15, settle_s: 0.1, finger1_sensor_id: 0,\n"
      "             finger2_sensor_id: 1}\n"
      "  servo: {kind: TactileServo, params: {set_force_n: 1.0, set_x_m: 0.035, set_y_m: 0.04}}\n"
      "connections:\n" +
      Connections("left") + Connections("right") +
      "  - {from: left_slip.contacts, to: supervisor.contacts1, capacity: 64}\n"
      "  - {from: right_slip.contacts, to: supervisor.contacts2}\n"
      "  - {from: left_slip.events, to: supervisor.events, capacity: 64}\n"
      "  - {from: left_slip.contacts, to: servo.contacts, capacity: 64}\n"
      "record:\n"
      "  path: \"" +
      log_path +
      "\"\n"
      "  streams: [left_slip.contacts, right_slip.contacts, supervisor.phase_events,\n"
      "            supervisor.gripper, servo.status]\n";
  std::unique_ptr<Graph> graph;
  try {
    graph = Graph::FromText(yaml, "grasp_plot.yaml", BuiltinCatalog());
  } catch (const ConfigError& e) {
    FAIL() << e.what();
  }
  Executor executor(*graph, RunOptions{0, 500, false, 32});
  executor.Start();
  ASSERT_TRUE(executor.WaitFor(60'000'000'000)) << "the run did not end";
  executor.Join();
  ASSERT_FALSE(executor.failure())
      << executor.failure()->stage << ": " << executor.failure()->message;
}

TEST(PlotGraph, GraspRunGivesForcesErrorsAndPhases) {
  const std::string log = vtp::testing::TempPath("grasp.vtlog");
  const std::string out = vtp::testing::TempPath("figures");
  RecordGraspRun(log);
  PlotResult result;
  try {
    result = PlotLog({log, out, {}});
  } catch (const PlotError& e) {
    FAIL() << e.what();
  }
  EXPECT_TRUE(result.warnings.empty());
  ASSERT_EQ(result.written.size(), 3u);
  EXPECT_EQ(result.written[0], out + "/forces.png");
  EXPECT_EQ(result.written[1], out + "/errors.png");
  EXPECT_EQ(result.written[2], out + "/phases.png");
  EXPECT_FALSE(std::filesystem::exists(out + "/cloud.png"));        // no PointCloud stream
  EXPECT_FALSE(std::filesystem::exists(out + "/disturbance.png"));  // no PlantTruth

  const auto& colours = SeriesColours();
  // Both fingers' ContactSet totals (different peak forces) and the supervisor's dashed
  // desired force, over the phase bands.
  const cv::Mat forces = ReadFigure(out + "/forces.png", kFigureSize);
  ASSERT_FALSE(forces.empty());
  EXPECT_GT(CountNonWhite(forces, kLeftOfLegend), 10000);
  EXPECT_GT(CountColour(forces, kLeftOfLegend, colours[0]), 300);
  EXPECT_GT(CountColour(forces, kLeftOfLegend, colours[1]), 300);
  EXPECT_GT(CountColour(forces, kLeftOfLegend, kBlack), 300);
  // Tactile servo dx and dy in one panel.
  const cv::Mat errors = ReadFigure(out + "/errors.png", kFigureSize);
  ASSERT_FALSE(errors.empty());
  EXPECT_GT(CountColour(errors, kLeftOfLegend, colours[0]), 100);
  EXPECT_GT(CountColour(errors, kLeftOfLegend, colours[1]), 100);
  // The timeline: make contact ... maintain as bands, one text line per change.
  const cv::Mat phases = ReadFigure(out + "/phases.png", kPhasesFigureSize);
  ASSERT_FALSE(phases.empty());
  EXPECT_GT(CountNonWhite(phases, {90, 70, 800, 100}), 40000);  // the shaded bands
  EXPECT_GT(CountNonWhite(phases, {60, 200, 600, 100}), 1000);  // the list of changes
  std::filesystem::remove_all(out);
  std::filesystem::remove(log);
}

}  // namespace
}  // namespace vtp::plot
