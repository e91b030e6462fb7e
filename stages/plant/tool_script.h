#pragma once
/// @file
/// ToolScript: the experimenter's arm program for PlantSim — a piecewise-constant tool
/// twist over time, e.g. "lift at 5 s for 2 s at 1 cm/s". One twist (body "tool", base and
/// expressed in "world") per PlantTruth it reads, for the plant's `twist` input.
///
/// `segments` is a flat list of 7-tuples [t_start_s, vx, vy, vz, wx, wy, wz] (m/s,
/// rad/s, in W) with increasing start times; each holds until the next starts, the last
/// forever; before the first the twist is zero. Time is the plant's (PlantTruth.time_s).
///
///   lift:
///     kind: ToolScript
///     params: {segments: [5, 0, 0, 0.01, 0, 0, 0,   7, 0, 0, 0, 0, 0, 0]}
///   connections:
///     - {from: plant.truth, to: lift.truth, capacity: 64, overflow: block}
///     - {from: lift.twist, to: plant.twist, capacity: 8, overflow: drop_oldest}

#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "pipeline/stage.h"
#include "stages/fusion/fusion_types.h"
#include "stages/plant/plant_types.h"

namespace vtp {

struct ToolScriptParams {
  std::vector<double> segments;

  template <class V>
  void Visit(V& v) {
    v("segments", segments,
      "flat list of [t_start_s, vx, vy, vz, wx, wy, wz] (m/s, rad/s in W), increasing times")
        .Satisfies("whole 7-tuples [t_start_s, vx, vy, vz, wx, wy, wz]",
                   [](const std::vector<double>& s) { return s.size() % 7 == 0; })
        .Satisfies("finite numbers", [](const std::vector<double>& s) { return AllFinite(s); })
        .Satisfies("7-tuples whose start times increase",
                   [](const std::vector<double>& s) { return StartTimesIncrease(s); });
  }
  static bool AllFinite(const std::vector<double>& segments);
  static bool StartTimesIncrease(const std::vector<double>& segments);
};

class ToolScript final : public StageOf<ToolScript> {
 public:
  using Params = ToolScriptParams;
  static constexpr std::string_view kKind = "ToolScript";
  static constexpr std::string_view kDoc =
      "scripted piecewise-constant tool twist over the plant's time, one per PlantTruth";

  explicit ToolScript(const Params& p);
  void Process() override;

  /// The scripted twist at plant time `t_s`: (v; ω).
  Eigen::Matrix<double, 6, 1> TwistAt(double t_s) const;

  InputPort<PlantTruth> truth{*this, "truth"};
  OutputPort<Twist> twist{*this, "twist"};

 private:
  Params p_;
  Message<PlantTruth> in_;
};

}  // namespace vtp
