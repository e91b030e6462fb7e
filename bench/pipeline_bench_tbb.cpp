#include "bench/pipeline_bench_tbb.h"

#include <sys/prctl.h>

#include <atomic>
#include <exception>
#include <memory>
#include <optional>
#include <thread>
#include <tuple>
#include <vector>

#include <oneapi/tbb/flow_graph.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/task_arena.h>

#include "bench/pipeline_bench_finger.h"

namespace vtp::bench {

namespace {

namespace flow = tbb::flow;
using FrameMsg = Message<TactileFrame>;
using ContactsMsg = Message<ContactSet>;
using TwistMsg = Message<Twist>;
using TwistPair = std::tuple<TwistMsg, TwistMsg>;
/// What releases frames from the limiter: an integral decrement, since a continue_msg
/// decrementer is a continue_receiver and fires only once all its predecessors sent one.
using Release = int;

constexpr int kArenaThreads = 2;

/// The camera's and the kinematics' newest values, shared by both fingers.
struct SampledInputs {
  explicit SampledInputs(flow::graph& g) : object(g), left_sensor(g), right_sensor(g) {}
  flow::overwrite_node<SensorPose>& sensor(int finger) {
    return finger == 0 ? left_sensor : right_sensor;
  }
  flow::overwrite_node<MarkerPose> object;
  flow::overwrite_node<SensorPose> left_sensor;
  flow::overwrite_node<SensorPose> right_sensor;
};

/// One finger's algorithms and nodes.
class FingerGraph {
 public:
  FingerGraph(flow::graph& g, int finger, int dds_domain, SampledInputs& sampled)
      : tactile_servo_(finger),
        visual_servo_(finger),
        fusion_(finger),
        writer_(finger, dds_domain),
        limiter(g, kCapacity),
        calib_node_(g, flow::serial,
                    [this](const FrameMsg& in, CalibPorts::output_ports_type& out) {
                      if (in.seq != next_seq_) out_of_order_.fetch_add(1);
                      next_seq_ = in.seq + 1;
                      if (calibration_.Run(in, calibrated_)) {
                        std::get<0>(out).try_put(calibrated_);
                      } else {
                        std::get<1>(out).try_put(1);
                      }
                    }),
        features_node_(g, flow::serial,
                       [this](const FrameMsg& in, FeaturePorts::output_ports_type& out) {
                         if (features_.Run(in, contacts_)) {
                           std::get<0>(out).try_put(contacts_);
                         } else {
                           bad_.fetch_add(1, std::memory_order_relaxed);
                           std::get<1>(out).try_put(1);
                         }
                       }),
        tactile_node_(g, flow::serial,
                      [this](const ContactsMsg& in, TwistPorts::output_ports_type& out) {
                        TwistMsg twist;
                        if (!tactile_servo_.Run(in, twist)) {
                          bad_.fetch_add(1, std::memory_order_relaxed);  // stale: never here
                          twist.origin_ns = in.origin_ns;
                        }
                        std::get<0>(out).try_put(twist);
                      }),
        visual_node_(
            g, flow::serial,
            [this, finger, &sampled](const ContactsMsg& in, TwistPorts::output_ports_type& out) {
              MarkerPose object;
              SensorPose sensor;
              std::optional<MarkerPose> o;
              std::optional<SensorPose> s;
              if (sampled.object.try_get(object)) o = object;
              if (sampled.sensor(finger).try_get(sensor)) s = sensor;
              TwistMsg twist;
              visual_servo_.Run(in, o, s, twist);
              std::get<0>(out).try_put(twist);
            }),
        join_(g),
        fusion_node_(g, flow::serial,
                     [this](const TwistPair& in, FusionPorts::output_ports_type& out) {
                       if (std::get<0>(in).seq != std::get<1>(in).seq) ++mispaired_;
                       TwistMsg twist;
                       fusion_.Run(std::get<0>(in), std::get<1>(in), twist);
                       twist.stamp_ns = SteadyNowNs();
                       std::get<0>(out).try_put(twist);
                     }),
        publish_node_(g, flow::serial, [this](const TwistMsg& m) {
          if (!writer_.Publish(m)) bad_.fetch_add(1, std::memory_order_relaxed);
          latency_.Record(SteadyNowNs() - m.origin_ns);
          last_ = m.payload;
          ++published_;
          return 1;
        }) {
    flow::make_edge(limiter, calib_node_);
    flow::make_edge(flow::output_port<0>(calib_node_), features_node_);
    flow::make_edge(flow::output_port<1>(calib_node_), limiter.decrementer());
    flow::make_edge(flow::output_port<0>(features_node_), tactile_node_);
    flow::make_edge(flow::output_port<0>(features_node_), visual_node_);
    flow::make_edge(flow::output_port<1>(features_node_), limiter.decrementer());
    flow::make_edge(flow::output_port<0>(tactile_node_), flow::input_port<0>(join_));
    flow::make_edge(flow::output_port<0>(visual_node_), flow::input_port<1>(join_));
    flow::make_edge(join_, fusion_node_);
    flow::make_edge(flow::output_port<0>(fusion_node_), publish_node_);
    flow::make_edge(publish_node_, limiter.decrementer());
  }

  /// Read after wait_for_all.
  std::uint64_t published() const { return published_; }
  std::uint64_t bad() const { return bad_.load(); }
  /// Frames that reached the calibration in another order than the source's.
  std::uint64_t out_of_order() const { return out_of_order_.load(); }
  /// Fusion inputs whose tactile and visual twists came from different frames.
  std::uint64_t mispaired() const { return mispaired_; }
  const Twist& last() const { return last_; }
  LatencySummary latency() const { return latency_.Summarize(); }

 private:
  using CalibPorts = flow::multifunction_node<FrameMsg, std::tuple<FrameMsg, Release>>;
  using FeaturePorts = flow::multifunction_node<FrameMsg, std::tuple<ContactsMsg, Release>>;
  // Every node whose outputs' order matters puts them from its body: a serial
  // function_node does not keep its outputs in order (oneTBB 2021.8 spawns the next
  // input's task before it hands the current output to the successors, so another worker
  // can overtake it), and the queueing join then paired frame k's tactile twist with frame
  // k − 1's visual one (docs/benchmarks.md, fifth pass).
  using TwistPorts = flow::multifunction_node<ContactsMsg, std::tuple<TwistMsg>>;
  using FusionPorts = flow::multifunction_node<TwistPair, std::tuple<TwistMsg>>;

  FingerCalibration calibration_;
  FingerFeatures features_;
  FingerTactileServo tactile_servo_;
  FingerVisualServo visual_servo_;
  FingerFusion fusion_;
  TwistWriter writer_;
  FrameMsg calibrated_;  // scratch of the serial nodes
  ContactsMsg contacts_;
  LatencyHistogram latency_;
  std::uint64_t published_ = 0;
  std::atomic<std::uint64_t> bad_{0};
  std::uint64_t next_seq_ = 0;
  std::atomic<std::uint64_t> out_of_order_{0};
  std::uint64_t mispaired_ = 0;  // written by the serial fusion node only
  Twist last_;

 public:
  flow::limiter_node<FrameMsg, Release> limiter;

 private:
  CalibPorts calib_node_;
  FeaturePorts features_node_;
  TwistPorts tactile_node_;
  TwistPorts visual_node_;
  flow::join_node<TwistPair, flow::queueing> join_;
  FusionPorts fusion_node_;
  flow::function_node<TwistMsg, Release> publish_node_;
};

FrameMsg FrameAt(int finger, std::int64_t k, std::int64_t origin_ns) {
  const std::vector<TactileFrame>& rendered =
      SharedInputs().frames[static_cast<std::size_t>(finger)];
  return FrameMsg{rendered[static_cast<std::size_t>(k) % rendered.size()],
                  static_cast<std::uint64_t>(k), origin_ns, origin_ns};
}

/// A sensor driver's thread: puts frame k at start + k·period (late frames counted, the
/// phase kept, as vtpipe's sources do), its origin the time it is put or its slot.
void PaceFinger(FingerGraph& finger, int index, std::int64_t frames, std::int64_t start_ns,
                Origin origin, std::atomic<std::uint64_t>& late,
                std::atomic<std::uint64_t>& rejected) {
  prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);
  std::int64_t next_ns = start_ns;
  for (std::int64_t k = 0; k < frames; ++k) {
    SleepUntil(next_ns);
    const std::int64_t now = SteadyNowNs();
    const std::int64_t origin_ns = origin == Origin::kSlot ? next_ns : now;
    if (!finger.limiter.try_put(FrameAt(index, k, origin_ns))) rejected.fetch_add(1);
    next_ns += kTactilePeriodNs;
    if (now - next_ns >= kTactilePeriodNs) {
      const std::int64_t missed = (now - next_ns) / kTactilePeriodNs;
      late.fetch_add(static_cast<std::uint64_t>(missed));
      next_ns += missed * kTactilePeriodNs;
    }
  }
}

/// Puts camera frame k's object pose and the sensor poses.
void PutPoses(SampledInputs& sampled, bool hold_first, std::int64_t k) {
  const std::vector<MarkerPose>& poses = SharedInputs().poses;
  sampled.object.try_put(poses[hold_first ? 0 : static_cast<std::size_t>(k) % poses.size()]);
  for (int f = 0; f < kFingers; ++f) sampled.sensor(f).try_put(FingerSensorPose(f));
}

/// The camera and kinematics thread: poses at 30 Hz until `stop`, from frame 1 (frame 0
/// is put before the tactile sources start, so that free-running runs are deterministic).
void PaceCamera(SampledInputs& sampled, bool hold_first, std::int64_t start_ns,
                const std::atomic<bool>& stop) {
  prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);
  const auto period_ns = static_cast<std::int64_t>(1e9 / kCameraRateHz);
  for (std::int64_t k = 1; !stop.load(); ++k) {
    const std::int64_t next_ns = start_ns + k * period_ns;
    while (!stop.load() && SteadyNowNs() < next_ns) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (!stop.load()) PutPoses(sampled, hold_first, k);
  }
}

}  // namespace

RunResult RunTbb(const RunSpec& spec) {
  RunResult r;
  try {
    tbb::global_control workers(tbb::global_control::max_allowed_parallelism, kArenaThreads + 1);
    tbb::task_arena arena(kArenaThreads, /*reserved_for_masters=*/0);
    std::unique_ptr<flow::graph> g;
    std::unique_ptr<SampledInputs> sampled;
    std::vector<std::unique_ptr<FingerGraph>> fingers;
    std::vector<std::unique_ptr<flow::input_node<FrameMsg>>> sources;
    arena.execute([&] {
      g = std::make_unique<flow::graph>();
      sampled = std::make_unique<SampledInputs>(*g);
      for (int f = 0; f < kFingers; ++f) {
        fingers.push_back(std::make_unique<FingerGraph>(*g, f, spec.dds_domain, *sampled));
      }
      if (!spec.paced) {
        for (int f = 0; f < kFingers; ++f) {
          auto next = std::make_shared<std::int64_t>(0);
          sources.push_back(std::make_unique<flow::input_node<FrameMsg>>(
              *g, [f, next, n = spec.frames_per_finger](tbb::flow_control& fc) {
                const std::int64_t k = (*next)++;
                if (k >= n) {
                  fc.stop();
                  return FrameMsg{};
                }
                return FrameAt(f, k, (k + 1) * kTactilePeriodNs);  // virtual origins
              }));
          flow::make_edge(*sources.back(), fingers[static_cast<std::size_t>(f)]->limiter);
        }
      }
    });

    std::atomic<bool> stop_camera{false};
    std::atomic<std::uint64_t> late{0};
    std::atomic<std::uint64_t> rejected{0};
    const std::int64_t cpu0 = ProcessCpuNs();
    PutPoses(*sampled, !spec.paced, 0);  // camera frame 0, before the first tactile frame
    const std::int64_t t0 = SteadyNowNs();
    std::thread camera(PaceCamera, std::ref(*sampled), !spec.paced, t0, std::cref(stop_camera));
    struct StopCamera {  // also when wait_for_all rethrows a node's exception
      std::atomic<bool>& stop;
      std::thread& thread;
      ~StopCamera() {
        stop.store(true);
        if (thread.joinable()) thread.join();
      }
    } stop_camera_at_exit{stop_camera, camera};
    if (spec.paced) {
      std::vector<std::thread> pacers;
      for (int f = 0; f < kFingers; ++f) {
        pacers.emplace_back(PaceFinger, std::ref(*fingers[static_cast<std::size_t>(f)]), f,
                            spec.frames_per_finger, t0, spec.origin, std::ref(late),
                            std::ref(rejected));
      }
      for (std::thread& t : pacers) t.join();
      arena.execute([&] { g->wait_for_all(); });
    } else {
      arena.execute([&] {
        for (auto& s : sources) s->activate();
        g->wait_for_all();
      });
    }
    r.wall_ns = SteadyNowNs() - t0;
    r.cpu_ns = ProcessCpuNs() - cpu0;
    stop_camera.store(true);
    camera.join();
    r.late_frames = late.load();
    if (rejected.load() != 0)
      r.error = "the limiter refused " + std::to_string(rejected.load()) + " frames";
    for (int f = 0; f < kFingers; ++f) {
      const FingerGraph& fg = *fingers[static_cast<std::size_t>(f)];
      const auto i = static_cast<std::size_t>(f);
      r.twists[i] = fg.published();
      r.last_twist[i] = fg.last();
      r.finger_latency[i] = fg.latency();
      if (fg.bad() != 0) r.error = "bad frames, stale contacts or DDS write failures";
      if (fg.out_of_order() != 0) {
        r.error =
            std::to_string(fg.out_of_order()) + " frames reached the calibration out of order";
      }
      if (fg.mispaired() != 0) {
        r.error = std::to_string(fg.mispaired()) +
                  " fusion inputs paired a tactile and a visual twist of different frames";
      }
    }
    arena.execute([&] {
      sources.clear();
      fingers.clear();
      sampled.reset();
      g.reset();
    });
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  return r;
}

}  // namespace vtp::bench
