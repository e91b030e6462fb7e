// PlantSim in a closed loop under `clock: simulated`: a tiny controller answers each
// PlantTruth with a constant twist and a closing gripper command, which come back to
// the plant through `latest` edges (the legal cycle); the left array's frames go
// through TaxelCalibration and ContactFeatures to a ContactSink. Two runs are
// bit-identical.

#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "pipeline/config_error.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "stages/builtin_catalog.h"
#include "stages/io/contact_sink.h"
#include "stages/plant/plant_sim.h"

namespace vtp {
namespace {

struct LoopControllerParams {
  double v_x_m_s = 0.01;
  double v_gripper_m_s = -0.01;
  template <class V>
  void Visit(V& v) {
    v("v_x_m_s", v_x_m_s, "constant tool velocity along x of W");
    v("v_gripper_m_s", v_gripper_m_s, "constant opening rate");
  }
};

/// Answers every plant state with the same commands and hashes what it received.
class LoopController final : public StageOf<LoopController> {
 public:
  using Params = LoopControllerParams;
  static constexpr std::string_view kKind = "TestLoopController";
  static constexpr std::string_view kDoc = "test: constant twist and gripper command per truth";
  explicit LoopController(const Params& p) : p_(p) {}
  void Process() override {
    Message<PlantTruth> m;
    while (truth.Read(m)) {
      const PlantTruth& t = m.payload;
      const double values[] = {t.time_s,
                               t.X_WT.translation_m.x(),
                               t.X_WT.translation_m.y(),
                               t.X_WT.translation_m.z(),
                               t.X_WO.translation_m.z(),
                               t.opening_m,
                               t.contacts[0].normal_force_n,
                               t.contacts[1].normal_force_n,
                               t.contacts[0].x_m,
                               t.contacts[0].area_m2,
                               t.ft_force_n.x(),
                               t.ft_force_n.y(),
                               t.ft_torque_n_m.z()};
      for (double v : values) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, &v, sizeof bits);
        hash_ = (hash_ ^ bits) * 0x100000001B3ULL;
      }
      ++received_;
      last_ = t;
      Twist tw;
      tw.body.assign("tool");
      tw.base.assign("world");
      tw.expressed_in.assign("world");
      tw.linear_m_s = Eigen::Vector3d(p_.v_x_m_s, 0, 0);
      twist.Emit(tw, m.origin_ns);
      PlantCommand c;
      c.v_gripper_m_s = p_.v_gripper_m_s;
      gripper.Emit(c, m.origin_ns);
    }
  }
  InputPort<PlantTruth> truth{*this, "truth"};
  OutputPort<Twist> twist{*this, "twist"};
  OutputPort<PlantCommand> gripper{*this, "gripper"};

  std::uint64_t hash() const { return hash_; }
  std::uint64_t received() const { return received_; }
  const PlantTruth& last() const { return last_; }

 private:
  Params p_;
  std::uint64_t hash_ = 0xCBF29CE484222325ULL;
  std::uint64_t received_ = 0;
  PlantTruth last_;
};

const char* kGraph = R"(name: plant_loop
clock: simulated
groups: {plant: {wait: park}}
stages:
  plant:
    kind: PlantSim
    group: plant
    params: {control_rate_hz: 250, opening_m: 0.06, seed: 3}
  controller:
    kind: TestLoopController
    group: plant
  left_calib:
    kind: TaxelCalibration
    group: plant
    params: {gain_pa_per_count: 10, tare_frames: 10, crosstalk_ratio: 0.03}
  left_contacts:
    kind: ContactFeatures
    group: plant
    params: {threshold_pa: 300}
  left_sink:
    kind: ContactSink
    group: plant
connections:
  - {from: plant.truth, to: controller.truth, capacity: 64, overflow: block}
  - {from: controller.twist, to: plant.twist, capacity: 8, overflow: drop_oldest}
  - {from: controller.gripper, to: plant.gripper, capacity: 8, overflow: drop_oldest}
  - {from: plant.tactile_left, to: left_calib.raw, capacity: 64, overflow: block}
  - {from: left_calib.frames, to: left_contacts.frames, capacity: 64}
  - {from: left_contacts.contacts, to: left_sink.contacts, capacity: 64}
)";

struct Outcome {
  std::uint64_t hash = 0;
  std::uint64_t received = 0;
  std::uint64_t sink_checksum = 0;
  std::uint64_t sets_with_contact = 0;
  PlantTruth last;
};

Outcome RunLoop(std::int64_t steps) {
  Catalog catalog = BuiltinCatalog();
  catalog.Add<LoopController>();
  std::unique_ptr<Graph> graph;
  try {
    graph = Graph::FromText(kGraph, "plant_loop.yaml", catalog);
  } catch (const ConfigError& e) {
    ADD_FAILURE() << e.what();
    return {};
  }
  Executor executor(*graph, RunOptions{0, steps, false, 32});
  executor.Start();
  if (!executor.WaitFor(60'000'000'000)) {
    ADD_FAILURE() << "the run did not end";
    executor.RequestStop();
  }
  executor.Join();
  EXPECT_FALSE(executor.failure())
      << executor.failure()->stage << ": " << executor.failure()->message;
  const auto& controller = *static_cast<const LoopController*>(graph->FindStage("controller"));
  const auto& sink = *static_cast<const ContactSink*>(graph->FindStage("left_sink"));
  return {controller.hash(), controller.received(), sink.checksum(), sink.sets_with_contact(),
          controller.last()};
}

TEST(PlantGraph, ClosedLoopThroughLatestEdgesMovesAndGrasps) {
  constexpr std::int64_t kSteps = 700;  // 2.8 s: contact at ≈ 2 s
  const Outcome o = RunLoop(kSteps);
  EXPECT_EQ(o.received, static_cast<std::uint64_t>(kSteps));
  // The command arrives one step late at the earliest; each later step obeys it.
  const double moved_m = o.last.X_WT.translation_m.x();
  EXPECT_LE(moved_m, 0.01 * (kSteps - 1) * 0.004 + 1e-12);
  EXPECT_GE(moved_m, 0.01 * (kSteps - 3) * 0.004 - 1e-12);
  const double opening_m = o.last.opening_m;
  EXPECT_NEAR(opening_m, 0.06 - moved_m, 1e-12);  // both commands arrive together
  // Both fingers press, each with k·penetration.
  for (const PlantContactTruth& c : o.last.contacts) {
    EXPECT_TRUE(c.in_contact);
    EXPECT_NEAR(c.normal_force_n, 1000 * 0.5 * (0.04 - opening_m), 1e-9);
  }
  // The real tactile chain saw the contact.
  EXPECT_GT(o.sets_with_contact, 100u);
}

TEST(PlantGraph, CatalogBuildsPlantSimFromDefaultsAndYamlLists) {
  const KindInfo* kind = BuiltinCatalog().Find("PlantSim");
  ASSERT_NE(kind, nullptr);
  EXPECT_TRUE(kind->is_source);
  std::vector<ParamProblem> problems;
  std::unique_ptr<Stage> stage = kind->make(YAML::Node(), problems);
  EXPECT_TRUE(problems.empty());
  ASSERT_NE(stage, nullptr);
  EXPECT_EQ(stage->period_ns(), 4'000'000);
  problems.clear();
  stage =
      kind->make(YAML::Load("{object: cup, added_mass_schedule: [40, 0.06, 55, 0.08]}"), problems);
  EXPECT_TRUE(problems.empty());
  ASSERT_NE(stage, nullptr);
  EXPECT_EQ(static_cast<PlantSim&>(*stage).model().params().added_mass_schedule.size(), 4u);
  problems.clear();
  stage = kind->make(YAML::Load("{object: teapot}"), problems);
  EXPECT_EQ(stage, nullptr);
  ASSERT_FALSE(problems.empty());
  EXPECT_EQ(problems[0].field, "object");
}

TEST(PlantGraph, TwoRunsAreBitIdentical) {
  const Outcome a = RunLoop(650);
  const Outcome b = RunLoop(650);
  EXPECT_EQ(a.received, b.received);
  EXPECT_EQ(a.hash, b.hash);
  EXPECT_EQ(a.sink_checksum, b.sink_checksum);
}

}  // namespace
}  // namespace vtp
