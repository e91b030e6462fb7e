#include "bench/pipeline_bench_common.h"

#include <sys/prctl.h>
#include <time.h>

#include <chrono>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "pipeline/check.h"
#include "pipeline/config_error.h"
#include "pipeline/cpu_pause.h"
#include "pipeline/param_visitors.h"
#include "pipeline/params.h"
#include "stages/fusion/tactile_servo.h"
#include "stages/fusion/twist_fusion_stage.h"
#include "stages/tactile/contact_features.h"
#include "stages/tactile/taxel_calibration.h"
#include "stages/visual_servo/visual_servo.h"

namespace vtp::bench {

const char* FingerName(int finger) { return finger == 0 ? "left" : "right"; }

// The 16×16 arrays have a 5 mm pitch and 4000 counts/N: gain = 1 / (4000 · 25e-6 m²) =
// 10 Pa per count; the crosstalk matches the simulator's coupling_ratio (as
// graphs/tactile_16x16.yaml).
std::string CalibrationParamsYaml() {
  return "{gain_pa_per_count: 10, tare_frames: 10, drift_tau_s: 30, crosstalk_ratio: 0.03}";
}

std::string FeatureParamsYaml() {
  return "{threshold_pa: 150, noise_frames: 100, noise_k: 6, hysteresis_ratio: 0.5, "
         "connectivity: 8}";
}

std::string TactileServoParamsYaml(int finger) {
  return std::string("{set_force_n: 0.8, set_x_m: 0.0375, set_y_m: 0.0375, sensor_frame: ") +
         FingerName(finger) + "_sensor}";
}

std::string VisualServoParamsYaml(int finger) {
  return std::string("{mode: maintain_adjust, contact_target_o_m: \"0 0.01 0\", ") +
         "position_gain_per_s: 2, max_speed_m_s: 0.02, body_frame: " + FingerName(finger) +
         "_sensor}";
}

namespace {
// Two fingertips 3 cm either side of the object along y, 0.5 m in front of the camera:
// the left sensor unrotated, the right one turned by π about x.
constexpr double kSensorY[kFingers] = {-0.03, 0.03};
constexpr double kSensorQuatWxyz[kFingers][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}};
constexpr double kSensorZ = 0.5;
}  // namespace

std::string FusionParamsYaml(int finger) {
  const double* q = kSensorQuatWxyz[finger];
  // visual_timeout_s: 0 — the stale-visual check compares wall-clock stamps, so a thread
  // preempted for 0.1 s (a loaded machine) would change the outputs of one variant only;
  // both variants' visual twists come with every tactile frame, so it never fires here.
  return "{p_tact_diagonal: [0, 0, 1, 1, 1, 0], p_vis_diagonal: [1, 1, 0, 0, 0, 0], "
         "priority: tactile, visual_timeout_s: 0, sensor_xyz_m: [0, " +
         std::to_string(kSensorY[finger]) + ", " + std::to_string(kSensorZ) +
         "], sensor_quat_wxyz: [" + std::to_string(q[0]) + ", " + std::to_string(q[1]) + ", " +
         std::to_string(q[2]) + ", " + std::to_string(q[3]) +
         "], sensor_frame: " + FingerName(finger) + "_sensor}";
}

SensorPose FingerSensorPose(int finger) {
  SensorPose s;
  s.sensor_id = static_cast<std::uint32_t>(finger);
  s.frame.assign(std::string(FingerName(finger)) + "_sensor");
  s.base.assign("world");
  s.valid = true;
  const double* q = kSensorQuatWxyz[finger];
  s.X_WS.rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  s.X_WS.translation_m = Eigen::Vector3d(0, kSensorY[finger], kSensorZ);
  return s;
}

std::string TwistTopic(int finger) {
  return std::string("vtp/bench/") + FingerName(finger) + "/twist";
}

template <class P>
P ParseParams(const std::string& yaml, const std::string& what) {
  P params;
  std::vector<ParamProblem> problems;
  YamlParamReader reader(YAML::Load(yaml), problems);
  params.Visit(reader);
  reader.ReportUnknownKeys();
  if (!problems.empty()) {
    std::string message = what + ":";
    for (const ParamProblem& p : problems) message += " " + p.message + ";";
    throw ConfigError(problems.front().field, message);
  }
  ValidateParams(params);
  return params;
}

template TaxelCalibrationParams ParseParams(const std::string&, const std::string&);
template ContactFeaturesParams ParseParams(const std::string&, const std::string&);
template TactileServoParams ParseParams(const std::string&, const std::string&);
template VisualServoParams ParseParams(const std::string&, const std::string&);
template TwistFusionParams ParseParams(const std::string&, const std::string&);

namespace {
const Inputs* g_inputs = nullptr;
}  // namespace

const Inputs& SharedInputs() {
  VTP_CHECK(g_inputs != nullptr);
  return *g_inputs;
}
void SetSharedInputs(const Inputs* inputs) { g_inputs = inputs; }

std::int64_t SteadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::int64_t ProcessCpuNs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return std::int64_t{t.tv_sec} * 1'000'000'000 + t.tv_nsec;
}

void SleepUntil(std::int64_t deadline_ns) {
  constexpr std::int64_t kSpinWindowNs = 20'000;
  for (std::int64_t now = SteadyNowNs(); now < deadline_ns; now = SteadyNowNs()) {
    if (deadline_ns - now > kSpinWindowNs) {
      std::this_thread::sleep_for(std::chrono::nanoseconds(deadline_ns - now - kSpinWindowNs / 2));
    } else {
      CpuPause();
    }
  }
}

}  // namespace vtp::bench
