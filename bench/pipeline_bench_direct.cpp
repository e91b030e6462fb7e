#include "bench/pipeline_bench_direct.h"

#include <time.h>

#include <barrier>
#include <optional>
#include <thread>
#include <vector>

#include "bench/pipeline_bench_finger.h"

namespace vtp::bench {

namespace {
/// CPU time of the calling thread: unlike wall time, not inflated when the machine's
/// other processes preempt the loop.
std::int64_t ThreadCpuNs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return std::int64_t{t.tv_sec} * 1'000'000'000 + t.tv_nsec;
}

/// One finger's algorithms, fresh, with their inputs (virtual origins, the first camera
/// pose) and the messages between them.
struct DirectChain {
  DirectChain(int finger, int dds_domain)
      : tactile_servo(finger),
        visual_servo(finger),
        fusion(finger),
        writer(finger, dds_domain),
        object(SharedInputs().poses.front()),
        sensor(FingerSensorPose(finger)),
        rendered(SharedInputs().frames[static_cast<std::size_t>(finger)]) {}

  /// Frame k of the replay into `raw`.
  void Load(std::int64_t k) {
    raw.payload = rendered[static_cast<std::size_t>(k) % rendered.size()];
    raw.seq = static_cast<std::uint64_t>(k);
    raw.origin_ns = (k + 1) * kTactilePeriodNs;
  }

  FingerCalibration calibration;
  FingerFeatures features;
  FingerTactileServo tactile_servo;
  FingerVisualServo visual_servo;
  FingerFusion fusion;
  TwistWriter writer;
  const std::optional<MarkerPose> object;
  const std::optional<SensorPose> sensor;
  const std::vector<TactileFrame>& rendered;
  Message<TactileFrame> raw;
  Message<TactileFrame> calibrated;
  Message<ContactSet> contacts;
  Message<Twist> tactile;
  Message<Twist> visual;
  Message<Twist> fused;
};

struct UntimedCpu {
  std::int64_t total_ns = 0;
  std::int64_t first_frame_ns = 0;  ///< of total_ns: the calibrator is built at the first frame
};

/// `frames` frames of `finger`'s chain as plain calls, no clock read but the stamp's;
/// returns the calling thread's CPU time for them (the DDS writer made before it).
UntimedCpu RunUntimed(int finger, std::int64_t frames, int dds_domain,
                      std::barrier<>* start = nullptr) {
  DirectChain c(finger, dds_domain);
  if (start != nullptr) start->arrive_and_wait();
  UntimedCpu cpu;
  const std::int64_t cpu0 = ThreadCpuNs();
  for (std::int64_t k = 0; k < frames; ++k) {
    if (k == 1) cpu.first_frame_ns = ThreadCpuNs() - cpu0;
    c.Load(k);
    if (c.calibration.Run(c.raw, c.calibrated) && c.features.Run(c.calibrated, c.contacts)) {
      c.tactile_servo.Run(c.contacts, c.tactile);
      c.visual_servo.Run(c.contacts, c.object, c.sensor, c.visual);
      c.fusion.Run(c.tactile, c.visual, c.fused);
      c.fused.stamp_ns = SteadyNowNs();  // the one clock read the chain needs: the stamp
      c.writer.Publish(c.fused);
    }
  }
  cpu.total_ns = ThreadCpuNs() - cpu0;
  return cpu;
}
}  // namespace

StepCosts MeasureStepCosts(std::int64_t frames, int dds_domain) {
  std::array<std::int64_t, StepCosts::kSteps> sum_ns{};
  std::array<std::int64_t, StepCosts::kSteps> count{};
  {
    DirectChain c(0, dds_domain);
    for (std::int64_t k = 0; k < frames; ++k) {
      c.Load(k);
      std::array<std::int64_t, StepCosts::kSteps + 1> t{};
      int steps = 0;
      t[0] = SteadyNowNs();
      if (c.calibration.Run(c.raw, c.calibrated)) {
        t[++steps] = SteadyNowNs();
        if (c.features.Run(c.calibrated, c.contacts)) {
          t[++steps] = SteadyNowNs();
          c.tactile_servo.Run(c.contacts, c.tactile);
          t[++steps] = SteadyNowNs();
          c.visual_servo.Run(c.contacts, c.object, c.sensor, c.visual);
          t[++steps] = SteadyNowNs();
          c.fusion.Run(c.tactile, c.visual, c.fused);
          c.fused.stamp_ns = SteadyNowNs();
          t[++steps] = c.fused.stamp_ns;
          c.writer.Publish(c.fused);
          t[++steps] = SteadyNowNs();
        }
      }
      for (int s = 0; s < steps; ++s) {
        sum_ns[static_cast<std::size_t>(s)] +=
            t[static_cast<std::size_t>(s) + 1] - t[static_cast<std::size_t>(s)];
        ++count[static_cast<std::size_t>(s)];
      }
    }
  }
  StepCosts costs;
  const UntimedCpu untimed = RunUntimed(0, frames, dds_domain);
  costs.untimed_total_ns = static_cast<double>(untimed.total_ns) / static_cast<double>(frames);
  costs.first_frame_ns = static_cast<double>(untimed.first_frame_ns);
  costs.frames = frames;
  for (int s = 0; s < StepCosts::kSteps; ++s) {
    const auto i = static_cast<std::size_t>(s);
    costs.mean_ns[i] =
        count[i] > 0 ? static_cast<double>(sum_ns[i]) / static_cast<double>(count[i]) : 0.0;
    costs.total_ns += costs.mean_ns[i];
  }
  return costs;
}

double MeasureBothFingersUntimed(std::int64_t frames, int dds_domain) {
  std::barrier<> start(kFingers);
  std::array<std::int64_t, kFingers> cpu_ns{};
  {
    std::vector<std::jthread> threads;
    for (int f = 0; f < kFingers; ++f) {
      threads.emplace_back([&, f] {
        cpu_ns[static_cast<std::size_t>(f)] = RunUntimed(f, frames, dds_domain, &start).total_ns;
      });
    }
  }
  std::int64_t total = 0;
  for (const std::int64_t ns : cpu_ns) total += ns;
  return static_cast<double>(total) / static_cast<double>(kFingers * frames);
}

}  // namespace vtp::bench
