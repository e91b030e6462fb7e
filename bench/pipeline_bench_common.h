#pragma once
/// @file
/// What both variants of bench/pipeline_bench share: the rates, the stage parameters (one
/// YAML text per stage, which the vtpipe graph embeds and the TBB variant reads with the
/// same parameter reader), the pre-rendered inputs and the shape of a run's result.

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/metrics.h"
#include "stages/fusion/fusion_types.h"
#include "stages/fusion/sensor_pose.h"
#include "stages/tactile/tactile_frame.h"
#include "stages/vision/vision_types.h"

namespace vtp::bench {

constexpr double kTactileRateHz = 1900;
constexpr double kCameraRateHz = 30;
constexpr std::int64_t kTactilePeriodNs = 526'316;  // 1 / 1.9 kHz
constexpr int kFingers = 2;
/// Capacity of every vtpipe edge, and of the TBB variant's in-flight limiter.
constexpr int kCapacity = 64;

/// The two fingers: 0 left, 1 right.
const char* FingerName(int finger);

/// Each stage's `params:` as YAML flow maps (identical for both variants).
std::string CalibrationParamsYaml();
std::string FeatureParamsYaml();
std::string TactileServoParamsYaml(int finger);
std::string VisualServoParamsYaml(int finger);
std::string FusionParamsYaml(int finger);
/// The kinematics' constant pose of a finger's sensor (the same X_WS TwistFusion is given).
SensorPose FingerSensorPose(int finger);
std::string TwistTopic(int finger);

/// Reads a parameter struct from YAML text with the project's parameter reader, then
/// validates it. @throws ConfigError naming the problems.
template <class P>
P ParseParams(const std::string& yaml, const std::string& what);

/// Inputs rendered once, before any timed run, and replayed by both variants.
struct Inputs {
  /// TactileSim frames (raw counts) of each finger; replay loops over them.
  std::array<std::vector<TactileFrame>, kFingers> frames;
  /// Object poses from CameraSim → MarkerPose, one per camera frame; replay loops.
  std::vector<MarkerPose> poses;
  double tactile_render_ns = 0;  ///< TactileSim cost per frame
  double camera_render_ns = 0;   ///< CameraSim + MarkerPose cost per camera frame
};
/// Renders the inputs (a second or two). @throws std::runtime_error on a bad render.
Inputs RenderInputs();
/// The process-wide inputs the bench stages replay (set once in main).
const Inputs& SharedInputs();
void SetSharedInputs(const Inputs* inputs);

/// What a tactile frame's origin_ns is.
enum class Origin {
  kEmit,     ///< when the source emits it (as TactileSim does)
  kSlot,     ///< its sampling slot, first + m / 1.9 kHz: counts a late source's delay too
  kVirtual,  ///< k / 1.9 kHz from 0, deterministic (free-running runs)
};

/// How a run is driven.
struct RunSpec {
  bool paced = true;  ///< sources at 1.9 kHz (else tactile sources free-run)
  Origin origin = Origin::kEmit;
  std::int64_t frames_per_finger = 0;
  int dds_domain = 0;
};

/// What a run measured and produced.
struct RunResult {
  std::string error;  ///< empty when the run was good
  std::int64_t wall_ns = 0;
  std::int64_t cpu_ns = 0;
  std::array<std::uint64_t, kFingers> twists{};  ///< twists published per finger
  std::array<Twist, kFingers> last_twist{};      ///< the last twist published per finger
  std::uint64_t late_frames = 0;                 ///< paced sources behind by a period
  std::uint64_t refused_frames = 0;              ///< TBB, paced: frames the full limiter refused
  /// Per finger, tactile origin_ns → end of the DDS write (meaningful in paced runs).
  std::array<LatencySummary, kFingers> finger_latency{};
  /// vtpipe only: the left finger's stages, mean time inside Process() (ns).
  std::vector<std::pair<std::string, double>> stage_process_ns;
  double frames_per_s() const {
    const double n = static_cast<double>(twists[0] + twists[1]);
    return wall_ns > 0 ? n * 1e9 / static_cast<double>(wall_ns) : 0.0;
  }
  /// CPU time of the whole process per published twist: moves less than wall time when
  /// the machine's other load takes cores away.
  double cpu_ns_per_frame() const {
    const double n = static_cast<double>(twists[0] + twists[1]);
    return n > 0 ? static_cast<double>(cpu_ns) / n : 0.0;
  }
};

std::int64_t SteadyNowNs();
std::int64_t ProcessCpuNs();
/// Sleeps until `deadline_ns` (steady clock) as vtpipe's executor paces its sources:
/// sleeps while more than 20 µs are left (waking 10 µs early), then spins.
void SleepUntil(std::int64_t deadline_ns);

}  // namespace vtp::bench
