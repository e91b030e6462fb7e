#pragma once
/// @file
/// The bench's own vtpipe stages: sources replaying the pre-rendered inputs
/// (SharedInputs()) and a sink that keeps MarkerPoses (used to pre-render them), and
/// the catalog of the built-in kinds plus these.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "bench/pipeline_bench_common.h"
#include "pipeline/catalog.h"
#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "pipeline/stage.h"

namespace vtp::bench {

/// Counts the TactileReplay sources that finished, so that the run's main thread can
/// wait for them without polling: on this VM a timer wake-up costs ~16 µs of CPU, so a
/// 200 µs poll put ~6 % of a core into the CPU per frame measured, which TBB's
/// wait_for_all does not pay.
class FinishedSources {
 public:
  void Reset();
  void Add();
  /// True once `count` sources finished; false after `timeout`.
  bool WaitFor(int count, std::chrono::milliseconds timeout);

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  int finished_ = 0;
};
FinishedSources& TactileSourcesFinished();

struct TactileReplayParams {
  int finger = 0;
  double rate_hz = kTactileRateHz;
  std::int64_t frames = 1;
  std::string origin = "emit";
  template <class V>
  void Visit(V& v) {
    v("finger", finger, "0 left, 1 right: which pre-rendered TactileSim frames")
        .Satisfies("0 or 1", [](int f) { return f == 0 || f == 1; });
    v("rate_hz", rate_hz, "frame rate; 0 free-runs").NonNegative();
    v("frames", frames, "frames to emit (looping over the rendered ones), then finish").AtLeast(1);
    v("origin", origin,
      "origin_ns: emit (now), slot (the sampling slot: start + m / rate, late or not) or "
      "virtual (k / 1.9 kHz from 0: deterministic, for free-running runs)")
        .OneOf({"emit", "slot", "virtual"})
        .Satisfies("emit or virtual when rate_hz is 0 (slot needs a rate)",
                   [this](const std::string& o) { return o != "slot" || rate_hz > 0; });
  }
};

/// Replays a finger's TactileSim frames: frame k is rendered frame k mod their count.
class TactileReplay final : public StageOf<TactileReplay> {
 public:
  using Params = TactileReplayParams;
  static constexpr std::string_view kKind = "BenchTactileReplay";
  static constexpr std::string_view kDoc = "replays pre-rendered TactileSim frames";
  explicit TactileReplay(const Params& p);
  std::int64_t period_ns() const override { return period_ns_; }
  void Process() override;

  OutputPort<TactileFrame> frames{*this, "frames"};

 private:
  Params p_;
  std::int64_t period_ns_;
  Origin origin_;
  std::int64_t next_ = 0;
  std::int64_t slot0_ns_ = -1;  // estimate of slot 0: the executor's start
  std::int64_t last_slot_ = -1;
};

struct ArrayReplayParams {
  int side = 16;
  std::int64_t frames = 1;
  template <class V>
  void Visit(V& v) {
    v("side", side, "taxels per side of the square array (TactileSim frames rendered once)")
        .InRange(2, 32);
    v("frames", frames, "frames to emit as fast as they are taken, then finish").AtLeast(1);
  }
};

/// The scaling table's source (pipeline_bench_scaling.cpp): replays frames of a side ×
/// side array, free-running, origin k / 1.9 kHz.
class ArrayReplay final : public StageOf<ArrayReplay> {
 public:
  using Params = ArrayReplayParams;
  static constexpr std::string_view kKind = "BenchArrayReplay";
  static constexpr std::string_view kDoc = "replays TactileSim frames of one array size";
  explicit ArrayReplay(const Params& p);
  std::int64_t period_ns() const override { return 0; }
  /// Looks up the rendered frames once, before the threads start.
  void Start() override;
  void Process() override;

  OutputPort<TactileFrame> frames{*this, "frames"};

 private:
  Params p_;
  const std::vector<TactileFrame>* rendered_ = nullptr;
  std::int64_t next_ = 0;
};

struct PoseReplayParams {
  double rate_hz = kCameraRateHz;
  bool hold_first = false;
  template <class V>
  void Visit(V& v) {
    v("rate_hz", rate_hz, "camera frame rate").Positive();
    v("hold_first", hold_first, "emit the first pose every time (deterministic runs)");
  }
};

/// Replays the pre-rendered CameraSim → MarkerPose object poses at the camera's rate.
class PoseReplay final : public StageOf<PoseReplay> {
 public:
  using Params = PoseReplayParams;
  static constexpr std::string_view kKind = "BenchPoseReplay";
  static constexpr std::string_view kDoc = "replays pre-rendered MarkerPoses";
  explicit PoseReplay(const Params& p);
  std::int64_t period_ns() const override { return period_ns_; }
  void Process() override;

  OutputPort<MarkerPose> poses{*this, "poses"};

 private:
  Params p_;
  std::int64_t period_ns_;
  std::size_t next_ = 0;
};

struct KinematicsParams {
  int finger = 0;
  double rate_hz = kCameraRateHz;
  template <class V>
  void Visit(V& v) {
    v("finger", finger, "0 left, 1 right").Satisfies("0 or 1", [](int f) {
      return f == 0 || f == 1;
    });
    v("rate_hz", rate_hz, "pose rate").Positive();
  }
};

/// The kinematics of a fixed finger: FingerSensorPose(finger) at a rate.
class Kinematics final : public StageOf<Kinematics> {
 public:
  using Params = KinematicsParams;
  static constexpr std::string_view kKind = "BenchKinematics";
  static constexpr std::string_view kDoc = "a finger's constant sensor pose";
  explicit Kinematics(const Params& p);
  std::int64_t period_ns() const override { return period_ns_; }
  void Process() override { pose.Emit(pose_, NowNs()); }

  OutputPort<SensorPose> pose{*this, "pose"};

 private:
  std::int64_t period_ns_;
  SensorPose pose_;
};

/// Keeps every MarkerPose it reads (read it after Executor::Join).
class PoseCollector final : public StageOf<PoseCollector> {
 public:
  using Params = NoParams;
  static constexpr std::string_view kKind = "BenchPoseCollector";
  static constexpr std::string_view kDoc = "keeps MarkerPoses";
  explicit PoseCollector(const Params&) {}
  void Process() override;
  const std::vector<MarkerPose>& poses() const { return poses_; }

  InputPort<MarkerPose> in{*this, "poses"};

 private:
  Message<MarkerPose> message_;
  std::vector<MarkerPose> poses_;
};

/// BuiltinCatalog() plus the stages above.
const Catalog& BenchCatalog();

}  // namespace vtp::bench
