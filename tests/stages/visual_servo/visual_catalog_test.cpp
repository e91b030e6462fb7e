#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "pipeline/catalog.h"
#include "pipeline/param_visitors.h"
#include "stages/builtin_catalog.h"

namespace vtp {
namespace {

/// Builds a kind from YAML params through the catalog; returns the first problem's field.
std::string FirstProblemField(std::string_view kind, const std::string& yaml) {
  const KindInfo* info = BuiltinCatalog().Find(kind);
  EXPECT_NE(info, nullptr);
  std::vector<ParamProblem> problems;
  auto stage = info->make(YAML::Load(yaml), problems);
  if (problems.empty()) return stage ? "" : "?";
  return problems[0].field;
}

TEST(VisualServoStage, InTheCatalogAndParameterErrorsNameTheField) {
  EXPECT_EQ(FirstProblemField("VisualServo", "{}"), "");
  EXPECT_EQ(FirstProblemField("VisualServo", "{mode: fly}"), "mode");
  EXPECT_EQ(FirstProblemField("VisualServo", "{max_speed_m_s: -1}"), "max_speed_m_s");
  EXPECT_EQ(FirstProblemField("VisualServo", "{approach_point_o_m: \"1 2\"}"),
            "approach_point_o_m");
  EXPECT_EQ(FirstProblemField("VisualServo", "{explore_w_o: \"1 0 0\"}"), "explore_w_o");
  EXPECT_EQ(FirstProblemField("VisualServo", "{explore_speed_m_s: 0}"), "explore_speed_m_s");
  EXPECT_EQ(FirstProblemField("VisualServo", "{pitch_m: 0}"), "pitch_m");
  EXPECT_EQ(FirstProblemField("VisualServo", "{object_target_xyz_m: \"0 0 1\"}"),
            "object_target_xyz_m");
  EXPECT_EQ(
      FirstProblemField("VisualServo",
                        "{object_target_xyz_m: \"0 0 1\", object_target_quat_wxyz: \"2 0 0 0\"}"),
      "object_target_quat_wxyz");
  EXPECT_EQ(FirstProblemField("VisualServo", "{body_frame: \"\"}"), "body_frame");
  const KindInfo* info = BuiltinCatalog().Find("VisualServo");
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(info->ports.size(), 6u);
}

TEST(PointCloudStage, InTheCatalogAndParameterErrorsNameTheField) {
  EXPECT_EQ(FirstProblemField("PointCloud", "{}"), "");
  EXPECT_EQ(FirstProblemField("PointCloud", "{primitive: sphere}"), "primitive");
  EXPECT_EQ(FirstProblemField("PointCloud", "{publish_every: 0}"), "publish_every");
  EXPECT_EQ(FirstProblemField("PointCloud", "{max_points: 5000}"), "max_points");
  EXPECT_EQ(FirstProblemField("PointCloud", "{min_spacing_m: -1}"), "min_spacing_m");
  EXPECT_EQ(FirstProblemField("PointCloud", "{frame: \"\"}"), "frame");
}

TEST(VisualStages, ConstructFromDefaultsWithTheCatalogsPorts) {
  // The executor test's every-kind loop stops at an earlier kind that needs a parameter
  // (DdsPublish's topic), so both kinds are checked here the same way.
  for (std::string_view name : {"VisualServo", "PointCloud"}) {
    SCOPED_TRACE(name);
    const KindInfo* kind = BuiltinCatalog().Find(name);
    ASSERT_NE(kind, nullptr);
    for (const YAML::Node& params : {YAML::Node(), YAML::Node(YAML::NodeType::Map)}) {
      std::vector<ParamProblem> problems;
      std::unique_ptr<Stage> stage = kind->make(params, problems);
      EXPECT_TRUE(problems.empty());
      ASSERT_NE(stage, nullptr);
      EXPECT_EQ(stage->kind(), name);
      EXPECT_FALSE(stage->is_source());
      const std::vector<PortInfo> ports = DescribePorts(*stage);
      ASSERT_EQ(ports.size(), kind->ports.size());
      for (std::size_t i = 0; i < ports.size(); ++i) EXPECT_EQ(ports[i].type, kind->ports[i].type);
    }
  }
}

}  // namespace
}  // namespace vtp
