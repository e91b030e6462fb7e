#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "pipeline/catalog.h"
#include "pipeline/param_visitors.h"
#include "stages/builtin_catalog.h"
#include "stages/visual_servo/visual_params.h"

namespace vtp {
namespace {

/// Builds a kind from YAML params through the catalog; returns the first problem (field
/// and message), or an empty one when the stage was built.
ParamProblem FirstProblem(std::string_view kind, const std::string& yaml) {
  const KindInfo* info = BuiltinCatalog().Find(kind);
  EXPECT_NE(info, nullptr);
  std::vector<ParamProblem> problems;
  auto stage = info->make(YAML::Load(yaml), problems);
  if (problems.empty()) return {stage ? "" : "?", "", {}};
  return problems[0];
}

/// The first problem of `yaml` names `field` and says `rule`.
void ExpectProblem(std::string_view kind, const std::string& yaml, const std::string& field,
                   const std::string& rule) {
  SCOPED_TRACE(yaml);
  const ParamProblem problem = FirstProblem(kind, yaml);
  EXPECT_EQ(problem.field, field) << problem.message;
  EXPECT_THAT(problem.message, ::testing::HasSubstr(rule));
}

TEST(VisualServoStage, InTheCatalogAndParameterErrorsNameTheFieldAndRule) {
  EXPECT_EQ(FirstProblem("VisualServo", "{}").field, "");
  ExpectProblem("VisualServo", "{mode: fly}", "mode",
                "must be one of: approach, maintain_adjust, in_hand, explore, by_phase");
  ExpectProblem("VisualServo", "{max_speed_m_s: -1}", "max_speed_m_s",
                "max_speed_m_s = -1: must be finite and > 0 m/s");
  ExpectProblem("VisualServo", "{approach_point_o_m: \"1 2\"}", "approach_point_o_m",
                std::string("must be ") + visual::kVector3Rule);
  ExpectProblem("VisualServo", "{explore_w_o: \"1 0 0\"}", "explore_w_o",
                "must be orthogonal to explore_u_o");
  ExpectProblem("VisualServo", "{explore_speed_m_s: 0}", "explore_speed_m_s",
                "explore_speed_m_s = 0: must be finite and > 0 m/s");
  ExpectProblem("VisualServo", "{pitch_m: 0}", "pitch_m", "pitch_m = 0: must be finite and > 0 m");
  ExpectProblem("VisualServo", "{object_target_xyz_m: \"0 0 1\"}", "object_target_xyz_m",
                "must be set together with object_target_quat_wxyz");
  ExpectProblem("VisualServo",
                "{object_target_xyz_m: \"0 0 1\", object_target_quat_wxyz: \"2 0 0 0\"}",
                "object_target_quat_wxyz", "must be a unit quaternion");
  ExpectProblem("VisualServo", "{body_frame: \"\"}", "body_frame",
                std::string("must be ") + visual::kFrameNameRule);
  const KindInfo* info = BuiltinCatalog().Find("VisualServo");
  ASSERT_NE(info, nullptr);
  EXPECT_EQ(info->ports.size(), 6u);
}

TEST(PointCloudStage, InTheCatalogAndParameterErrorsNameTheFieldAndRule) {
  EXPECT_EQ(FirstProblem("PointCloud", "{}").field, "");
  ExpectProblem("PointCloud", "{primitive: sphere}", "primitive",
                "must be one of: plane, cylinder, none");
  ExpectProblem("PointCloud", "{publish_every: 0}", "publish_every",
                "publish_every = 0: must be >= 1");
  ExpectProblem("PointCloud", "{max_points: 5000}", "max_points",
                "max_points = 5000: must be in [1, 2048]");
  ExpectProblem("PointCloud", "{min_spacing_m: -1}", "min_spacing_m",
                "min_spacing_m = -1: must be finite and >= 0 m");
  ExpectProblem("PointCloud", "{frame: \"\"}", "frame",
                std::string("must be ") + visual::kFrameNameRule);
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
