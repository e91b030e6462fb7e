#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <memory>
#include <string>
#include <vector>

#include "pipeline/config_error.h"
#include "pipeline/graph.h"
#include "stages/builtin_catalog.h"
#include "stages/supervisor/grasp_supervisor.h"
#include "tests/testing/expect_config_error.h"

namespace vtp {
namespace {

TEST(GraspSupervisorStage, CatalogConstructsItAndParamErrorsNameTheField) {
  const KindInfo* kind = BuiltinCatalog().Find("GraspSupervisor");
  ASSERT_NE(kind, nullptr);
  EXPECT_EQ(kind->ports.size(), 9u);
  std::vector<ParamProblem> problems;
  EXPECT_NE(kind->make(YAML::Node(), problems), nullptr);
  EXPECT_NE(kind->make(YAML::Node(YAML::NodeType::Map), problems), nullptr);
  EXPECT_TRUE(problems.empty());
  const auto field_of = [&](const char* yaml) {
    problems.clear();
    EXPECT_EQ(kind->make(YAML::Load(yaml), problems), nullptr) << yaml;
    return problems.empty() ? std::string() : problems[0].field;
  };
  EXPECT_EQ(field_of("{mode: juggle}"), "mode");
  EXPECT_EQ(field_of("{grasp_gain_m_s_per_n: -1}"), "grasp_gain_m_s_per_n");
  EXPECT_EQ(field_of("{finger1_sensor_id: 2, finger2_sensor_id: 2}"), "finger2_sensor_id");
  EXPECT_EQ(field_of("{desired_force_n: 3.0}"), "over_force_n");
  EXPECT_EQ(field_of("{hold_s: -2}"), "hold_s");
  GraspSupervisorStageParams bad;
  bad.finger1_sensor_id = -1;
  EXPECT_CONFIG_ERROR(GraspSupervisor stage(bad), "finger1_sensor_id",
                      "finger1_sensor_id = -1: must be >= 0");
}

TEST(GraspSupervisorStage, WiresAfterTwoShearSlipChainsInAGraphFile) {
  const std::string yaml = R"(
name: grasp_chain
clock: simulated
stages:
  left_array: {kind: TactileSim, params: {rows: 8, cols: 8, pitch_m: 0.002, rate_hz: 250}}
  right_array: {kind: TactileSim, params: {rows: 8, cols: 8, pitch_m: 0.002, rate_hz: 250}}
  left_contacts: {kind: ContactFeatures}
  right_contacts: {kind: ContactFeatures}
  left_slip: {kind: ShearSlip}
  right_slip: {kind: ShearSlip}
  supervisor:
    kind: GraspSupervisor
    params: {mode: grasp, desired_force_n: 1.0, force_tolerance: 0.05,
             finger1_gain_m_s_per_n: 0.005, finger2_gain_m_s_per_n: 0.005,
             grasp_gain_m_s_per_n: 0.005, phi_threshold_rad: 0.0175,
             finger1_sensor_id: 0, finger2_sensor_id: 1}
connections:
  - {from: left_array.frames, to: left_contacts.frames}
  - {from: right_array.frames, to: right_contacts.frames}
  - {from: left_contacts.contacts, to: left_slip.features}
  - {from: right_contacts.contacts, to: right_slip.features}
  - {from: left_slip.contacts, to: supervisor.contacts1}
  - {from: right_slip.contacts, to: supervisor.contacts2}
  - {from: left_slip.events, to: supervisor.events}
)";
  std::unique_ptr<Graph> graph;
  ASSERT_NO_THROW(graph = Graph::FromText(yaml, "grasp.yaml", BuiltinCatalog()));
  EXPECT_NE(graph->FindStage("supervisor"), nullptr);
}

}  // namespace
}  // namespace vtp
