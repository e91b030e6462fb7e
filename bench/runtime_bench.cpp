/// @file
/// Framework overhead of the vtpipe runtime, against hand-written code in the same
/// process.
///
/// Throughput: a free-running source, five pass-through stages and a counting sink,
/// every edge `overflow: block` with capacity 1024, (a) in one group and (b) split over
/// two groups (source and two passes in `a`, three passes and the sink in `b`). The
/// baselines do the same work without the framework: the five pass-through functions
/// called in a plain loop (one group), and two threads joined by one vtp::SpscRing (two
/// groups).
///
/// Latency: the same chain across two groups (wait: spin_then_park), the source paced
/// at 2 kHz and at 20 kHz for about a second; end to end at the sink (origin → end of
/// Process) and per edge (origin → popped). The baseline is a hand-written two-thread
/// paced loop with the executor's waiting constants: the producer sleeps until it is
/// within the spin window of its deadline, then spins; the consumer spins
/// kSpinsBeforePark pauses, then parks on a vtp::EventCount. (The executor also spins
/// its source group after each frame, and counts spins in loop passes, not pauses.)
///
/// A diagnostic variant (vtpipe_a_park) runs the source's group with `wait: park`, which
/// shows what the source group's spinning costs the consumer when cores are scarce.
///
/// Besides wall time, each run reports `cores` (process CPU time / wall time) and, for
/// throughput, cpu_ns_per_msg: on a loaded machine CPU time per message moves less than
/// wall time. Every run is checked (message counts, a checksum, no drops, no stage
/// failure) and bounded by a watchdog, so a runtime bug fails the benchmark instead of
/// hanging it. After the runs, a table of ratios vtpipe / hand-written. The machine is
/// noisy; the ratios mean more than the absolute numbers.

#include <sys/prctl.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include <benchmark/benchmark.h>

#include "pipeline/catalog.h"
#include "pipeline/config_error.h"
#include "pipeline/cpu_pause.h"
#include "pipeline/event_count.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "pipeline/message.h"
#include "pipeline/metrics.h"
#include "pipeline/ring_buffer.h"
#include "pipeline/stage.h"

namespace vtp {
namespace {

constexpr std::size_t kCapacity = 1024;
constexpr int kPassCount = 5;
constexpr std::int64_t kThroughputFrames = 200'000;
constexpr double kLatencySeconds = 1.0;
// The executor's waiting constants (pipeline/executor.cpp), mirrored by the baselines.
constexpr int kSpinsBeforePark = 4000;
constexpr std::int64_t kSpinWindowNs = 60'000;
constexpr std::int64_t kMaxParkNs = 50'000'000;
// Generous: an iteration takes well under a second; only a broken runtime gets near.
constexpr std::int64_t kRunTimeoutNs = 30'000'000'000;
constexpr std::int64_t kStopTimeoutNs = 5'000'000'000;

std::int64_t SteadyNowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// CPU time of all the process's threads.
std::int64_t ProcessCpuNs() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return std::int64_t{t.tv_sec} * 1'000'000'000 + t.tv_nsec;
}

/// Wall and process CPU time of one run.
struct RunTime {
  std::int64_t wall_ns = 0;
  std::int64_t cpu_ns = 0;
  /// Cores kept busy on average: how much the waiting costs besides latency.
  double cores() const {
    return wall_ns > 0 ? static_cast<double>(cpu_ns) / static_cast<double>(wall_ns) : 0.0;
  }
};

class Stopwatch {
 public:
  Stopwatch() : wall0_(SteadyNowNs()), cpu0_(ProcessCpuNs()) {}
  std::int64_t start_ns() const { return wall0_; }
  RunTime Elapsed() const { return {SteadyNowNs() - wall0_, ProcessCpuNs() - cpu0_}; }

 private:
  std::int64_t wall0_;
  std::int64_t cpu0_;
};

// ---- the work: one payload, one pass-through function ------------------------------

struct BenchTick {
  static constexpr std::string_view kTypeName = "BenchTick";
  std::int64_t value = 0;
};

/// The work of one pass-through stage, shared by the stage and the baselines.
inline BenchTick PassThrough(const BenchTick& tick) { return BenchTick{tick.value + 1}; }

/// The sum a sink sees after values 0 … frames-1 went through kPassCount passes.
constexpr std::int64_t ExpectedSum(std::int64_t frames) {
  return frames * (frames - 1) / 2 + kPassCount * frames;
}

// ---- the stages ----------------------------------------------------------------------

struct TickSourceParams {
  double rate_hz = 0;  // 0: free-run
  template <class V>
  void Visit(V& v) {
    v("rate_hz", rate_hz, "ticks per second; 0 free-runs").NonNegative();
  }
};

/// Emits 0, 1, 2, … on `out`, stamped with the time of emission as origin.
class TickSource final : public StageOf<TickSource> {
 public:
  using Params = TickSourceParams;
  static constexpr std::string_view kKind = "BenchTickSource";
  static constexpr std::string_view kDoc = "emits consecutive integers";
  explicit TickSource(const Params& p)
      : period_ns_(p.rate_hz > 0 ? std::llround(1e9 / p.rate_hz) : 0) {}
  std::int64_t period_ns() const override { return period_ns_; }
  void Process() override { out.Emit(BenchTick{next_++}, NowNs()); }

  OutputPort<BenchTick> out{*this, "out"};

 private:
  std::int64_t period_ns_;
  std::int64_t next_ = 0;
};

/// Applies PassThrough to each tick.
class PassStage final : public StageOf<PassStage> {
 public:
  using Params = NoParams;
  static constexpr std::string_view kKind = "BenchPass";
  static constexpr std::string_view kDoc = "forwards ticks, plus one";
  explicit PassStage(const Params&) {}
  void Process() override {
    if (!in.Read(message_)) return;
    out.Emit(PassThrough(message_.payload), message_.origin_ns);
  }

  InputPort<BenchTick> in{*this, "in"};
  OutputPort<BenchTick> out{*this, "out"};

 private:
  Message<BenchTick> message_;
};

/// Counts and sums what arrives; stores nothing. Read after Executor::Join.
class CountSink final : public StageOf<CountSink> {
 public:
  using Params = NoParams;
  static constexpr std::string_view kKind = "BenchCountSink";
  static constexpr std::string_view kDoc = "counts ticks";
  explicit CountSink(const Params&) {}
  void Process() override {
    if (!in.Read(message_)) return;
    ++count_;
    sum_ += message_.payload.value;
  }
  std::int64_t count() const { return count_; }
  std::int64_t sum() const { return sum_; }

  InputPort<BenchTick> in{*this, "in"};

 private:
  Message<BenchTick> message_;
  std::int64_t count_ = 0;
  std::int64_t sum_ = 0;
};

const Catalog& BenchCatalog() {
  static const Catalog catalog = [] {
    Catalog c;
    c.Add<TickSource>();
    c.Add<PassStage>();
    c.Add<CountSink>();
    return c;
  }();
  return catalog;
}

/// src → p1 → … → p5 → sink. With two groups, src, p1 and p2 run in `a`; p3, p4, p5
/// and sink in `b`, so p2.out → p3.in is the one edge that crosses threads. Group `b`
/// waits spin_then_park; `a` waits `wait_a`.
std::string ChainYaml(bool two_groups, double rate_hz, std::string_view wait_a = "spin_then_park") {
  std::ostringstream y;
  y << "name: chain\nclock: realtime\n";
  y << "groups: {a: {wait: " << wait_a << "}" << (two_groups ? ", b: {wait: spin_then_park}" : "")
    << "}\n";
  y << "stages:\n";
  y << "  src: {kind: " << TickSource::kKind << ", group: a, params: {rate_hz: " << rate_hz
    << "}}\n";
  std::vector<std::string> names = {"src"};
  for (int i = 1; i <= kPassCount; ++i) {
    const std::string name = "p" + std::to_string(i);
    y << "  " << name << ": {kind: " << PassStage::kKind
      << ", group: " << (two_groups && i > 2 ? "b" : "a") << "}\n";
    names.push_back(name);
  }
  y << "  sink: {kind: " << CountSink::kKind << ", group: " << (two_groups ? "b" : "a") << "}\n";
  names.push_back("sink");
  y << "connections:\n";
  for (std::size_t i = 0; i + 1 < names.size(); ++i) {
    y << "  - {from: " << names[i] << ".out, to: " << names[i + 1] << ".in, capacity: " << kCapacity
      << ", overflow: block}\n";
  }
  return y.str();
}

// ---- running a graph, bounded and checked -------------------------------------------

/// Prints every stage's and edge's counters: what a hung or miscounted run looked like.
void PrintGraphState(const Graph& graph, const char* why) {
  std::fprintf(stderr, "runtime_bench: %s\n", why);
  for (Stage* stage : graph.stages()) {
    std::fprintf(stderr, "  stage %-6s processed %llu  end_of_stream %d\n", stage->name().c_str(),
                 static_cast<unsigned long long>(stage->metrics().processed.Get()),
                 stage->end_of_stream() ? 1 : 0);
  }
  for (const auto& edge : graph.edges()) {
    const EdgeMetrics& m = edge->metrics();
    std::fprintf(stderr, "  edge %-16s pushed %llu popped %llu size %zu/%zu dropped %llu+%llu\n",
                 edge->name().c_str(), static_cast<unsigned long long>(m.pushed.Get()),
                 static_cast<unsigned long long>(m.popped.Get()), edge->SizeApprox(),
                 edge->capacity(), static_cast<unsigned long long>(m.dropped_oldest.Get()),
                 static_cast<unsigned long long>(m.dropped_newest.Get()));
  }
  std::fflush(stderr);
}

/// Stops a run that takes longer than it should. After `timeout_ns` it prints the
/// graph's state and calls RequestStop; if the threads still have not ended after
/// kStopTimeoutNs more, the process exits with status 3 (a hang must not hang `make
/// bench`).
class Watchdog {
 public:
  Watchdog(Executor& executor, const Graph& graph, std::int64_t timeout_ns)
      : thread_([this, &executor, &graph, timeout_ns] { Watch(executor, graph, timeout_ns); }) {}
  ~Watchdog() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

  /// Call after Executor::Join returned.
  void Disarm() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    cv_.notify_all();
  }
  bool fired() const { return fired_.load(std::memory_order_acquire); }

 private:
  void Watch(Executor& executor, const Graph& graph, std::int64_t timeout_ns) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (cv_.wait_for(lock, std::chrono::nanoseconds(timeout_ns), [this] { return done_; })) {
      return;
    }
    fired_.store(true, std::memory_order_release);
    PrintGraphState(graph, "run did not end in time; requesting stop");
    executor.RequestStop();
    if (cv_.wait_for(lock, std::chrono::nanoseconds(kStopTimeoutNs), [this] { return done_; })) {
      return;
    }
    PrintGraphState(graph, "threads still running after RequestStop: runtime hang; exiting");
    std::_Exit(3);
  }

  std::mutex mutex_;
  std::condition_variable cv_;
  bool done_ = false;
  std::atomic<bool> fired_{false};
  std::thread thread_;
};

/// Runs `graph` to its end. Sets `time` to the span from Executor::Start to the end of
/// Executor::Join; returns "" or what went wrong.
std::string RunGraph(Graph& graph, const RunOptions& options, RunTime& time) {
  Executor executor(graph, options);
  Watchdog watchdog(executor, graph, kRunTimeoutNs);
  const Stopwatch stopwatch;
  executor.Start();
  executor.Join();
  time = stopwatch.Elapsed();
  watchdog.Disarm();
  if (const std::optional<StageFailure> failure = executor.failure()) {
    return "stage '" + failure->stage + "' failed: " + failure->message;
  }
  if (watchdog.fired()) return "run did not end within the timeout (state on stderr)";
  return "";
}

/// "" when every message arrived exactly once: sink count and checksum, and each edge
/// pushed and popped `frames` with no drops.
std::string CheckCounts(const Graph& graph, std::int64_t frames) {
  const auto* sink = dynamic_cast<const CountSink*>(graph.FindStage("sink"));
  if (sink == nullptr) return "no sink";
  std::ostringstream problems;
  if (sink->count() != frames) {
    problems << "sink received " << sink->count() << " of " << frames << " messages; ";
  }
  if (sink->sum() != ExpectedSum(frames)) {
    problems << "sink checksum " << sink->sum() << ", expected " << ExpectedSum(frames) << "; ";
  }
  for (const auto& edge : graph.edges()) {
    const EdgeMetrics& m = edge->metrics();
    const auto expected = static_cast<std::uint64_t>(frames);
    if (m.pushed.Get() != expected || m.popped.Get() != expected || m.dropped_oldest.Get() != 0 ||
        m.dropped_newest.Get() != 0) {
      problems << "edge " << edge->name() << ": pushed " << m.pushed.Get() << ", popped "
               << m.popped.Get() << ", dropped " << m.dropped_oldest.Get() << "+"
               << m.dropped_newest.Get() << ", expected " << frames << " and 0; ";
    }
  }
  std::string text = problems.str();
  if (!text.empty()) PrintGraphState(graph, ("wrong counts: " + text).c_str());
  return text;
}

/// Accumulates iterations; sets ns_per_msg (over all iterations), min_ns_per_msg (the
/// best iteration), cores (CPU time / wall time), cpu_ns_per_msg (CPU time of all
/// threads, spinning included; less sensitive than wall time to other load on the
/// machine) and items_per_second.
class ThroughputStats {
 public:
  void Add(benchmark::State& state, const RunTime& time, std::int64_t messages) {
    state.SetIterationTime(static_cast<double>(time.wall_ns) * 1e-9);
    total_ns_ += static_cast<double>(time.wall_ns);
    cpu_ns_ += static_cast<double>(time.cpu_ns);
    messages_ += messages;
    best_ = std::min(best_, static_cast<double>(time.wall_ns) / static_cast<double>(messages));
  }
  void Report(benchmark::State& state) const {
    if (messages_ == 0) return;
    state.SetItemsProcessed(messages_);
    state.counters["ns_per_msg"] = total_ns_ / static_cast<double>(messages_);
    state.counters["min_ns_per_msg"] = best_;
    state.counters["cores"] = cpu_ns_ / total_ns_;
    state.counters["cpu_ns_per_msg"] = cpu_ns_ / static_cast<double>(messages_);
  }

 private:
  double total_ns_ = 0;
  double cpu_ns_ = 0;
  std::int64_t messages_ = 0;
  double best_ = std::numeric_limits<double>::infinity();
};

/// Busy-wait step for the hand-written baselines: pause, yield after a while (so an
/// oversubscribed machine still progresses), give up at the deadline.
class Spinner {
 public:
  explicit Spinner(std::int64_t deadline_ns) : deadline_ns_(deadline_ns) {}
  /// One pause; false when the wait must give up.
  bool Spin() {
    if (++spins_ < kSpinsBeforePark) {
      CpuPause();
      return true;
    }
    std::this_thread::yield();
    return (spins_ & 255) != 0 || SteadyNowNs() < deadline_ns_;
  }
  void Reset() { spins_ = 0; }

 private:
  const std::int64_t deadline_ns_;
  int spins_ = 0;
};

// ---- throughput ----------------------------------------------------------------------

void BM_VtpipeChain(benchmark::State& state, bool two_groups) {
  const std::string yaml = ChainYaml(two_groups, /*rate_hz=*/0);
  const RunOptions options{.duration_s = 0, .max_frames = kThroughputFrames, .free_run = true};
  ThroughputStats stats;
  for (auto _ : state) {
    std::string error;
    try {
      std::unique_ptr<Graph> graph = Graph::FromText(yaml, "bench", BenchCatalog());
      RunTime time;
      error = RunGraph(*graph, options, time);
      if (error.empty()) error = CheckCounts(*graph, kThroughputFrames);
      if (error.empty()) stats.Add(state, time, kThroughputFrames);
    } catch (const std::exception& e) {
      error = e.what();
    }
    if (!error.empty()) {
      state.SkipWithError(error.c_str());
      break;
    }
  }
  stats.Report(state);
}

/// One group without the framework: the five functions in a loop.
void BM_DirectLoop(benchmark::State& state) {
  ThroughputStats stats;
  for (auto _ : state) {
    const Stopwatch stopwatch;
    std::int64_t count = 0;
    std::int64_t sum = 0;
    for (std::int64_t i = 0; i < kThroughputFrames; ++i) {
      BenchTick tick{i};
      for (int k = 0; k < kPassCount; ++k) {
        tick = PassThrough(tick);
        benchmark::DoNotOptimize(tick);  // keeps the five calls apart
      }
      ++count;
      sum += tick.value;
    }
    benchmark::DoNotOptimize(count);
    benchmark::DoNotOptimize(sum);
    const RunTime time = stopwatch.Elapsed();
    if (count != kThroughputFrames || sum != ExpectedSum(kThroughputFrames)) {
      state.SkipWithError("direct loop miscounted");
      break;
    }
    stats.Add(state, time, kThroughputFrames);
  }
  stats.Report(state);
}

/// Two groups without the framework: two passes on a producer thread, one SpscRing of
/// Message<BenchTick> (the edge's element type), three passes on the consumer.
void BM_HandWrittenTwoThreads(benchmark::State& state) {
  ThroughputStats stats;
  for (auto _ : state) {
    SpscRing<Message<BenchTick>> ring(kCapacity);
    std::atomic<bool> give_up{false};
    const Stopwatch stopwatch;
    const std::int64_t deadline_ns = stopwatch.start_ns() + kRunTimeoutNs;
    std::thread producer([&ring, &give_up, deadline_ns] {
      Spinner spinner(deadline_ns);
      for (std::int64_t i = 0; i < kThroughputFrames; ++i) {
        const Message<BenchTick> message{PassThrough(PassThrough(BenchTick{i})),
                                         static_cast<std::uint64_t>(i), 0, 0};
        while (!ring.TryPush(message)) {
          if (!spinner.Spin() || give_up.load(std::memory_order_relaxed)) {
            give_up.store(true, std::memory_order_relaxed);
            return;
          }
        }
        spinner.Reset();
      }
    });
    std::int64_t count = 0;
    std::int64_t sum = 0;
    Spinner spinner(deadline_ns);
    Message<BenchTick> message;
    while (count < kThroughputFrames) {
      if (ring.TryPop(message)) {
        ++count;
        sum += PassThrough(PassThrough(PassThrough(message.payload))).value;
        spinner.Reset();
      } else if (!spinner.Spin() || give_up.load(std::memory_order_relaxed)) {
        give_up.store(true, std::memory_order_relaxed);
        break;
      }
    }
    producer.join();
    const RunTime time = stopwatch.Elapsed();
    if (count != kThroughputFrames || sum != ExpectedSum(kThroughputFrames)) {
      state.SkipWithError(give_up.load() ? "hand-written two threads timed out"
                                         : "hand-written two threads miscounted");
      break;
    }
    stats.Add(state, time, kThroughputFrames);
  }
  stats.Report(state);
}

/// What one clock read costs; vtpipe reads the clock several times per stage and
/// message (Invoke's process timer, Emit's stamp, Read's edge latency).
void BM_SteadyClockNow(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(SteadyNowNs());
}

// ---- latency -------------------------------------------------------------------------

/// Per-edge latencies of the vtpipe latency runs, printed after the table.
struct EdgeLatency {
  std::string edge;
  LatencySummary summary;
};
std::map<std::string, std::vector<EdgeLatency>>& EdgeLatencies() {
  static std::map<std::string, std::vector<EdgeLatency>> latencies;
  return latencies;
}

void SetLatencyCounters(benchmark::State& state, const RunTime& time, const LatencySummary& e2e,
                        const LatencySummary& cross, std::uint64_t late_frames) {
  state.SetIterationTime(static_cast<double>(time.wall_ns) * 1e-9);
  state.counters["cores"] = time.cores();
  state.counters["p50_ns"] = static_cast<double>(e2e.p50_ns);
  state.counters["p99_ns"] = static_cast<double>(e2e.p99_ns);
  state.counters["p999_ns"] = static_cast<double>(e2e.p999_ns);
  state.counters["max_ns"] = static_cast<double>(e2e.max_ns);
  state.counters["msgs"] = static_cast<double>(e2e.count);
  state.counters["xedge_p50_ns"] = static_cast<double>(cross.p50_ns);
  state.counters["xedge_p99_ns"] = static_cast<double>(cross.p99_ns);
  state.counters["xedge_p999_ns"] = static_cast<double>(cross.p999_ns);
  state.counters["late"] = static_cast<double>(late_frames);
}

/// "2kHz" for 2000.
std::string RateLabel(double rate_hz) {
  return std::to_string(std::llround(rate_hz / 1000)) + "kHz";
}

std::int64_t LatencyFrames(double rate_hz) { return std::llround(rate_hz * kLatencySeconds); }

void BM_VtpipeLatency(benchmark::State& state, double rate_hz, std::string wait_a) {
  const std::string yaml = ChainYaml(/*two_groups=*/true, rate_hz, wait_a);
  const std::int64_t frames = LatencyFrames(rate_hz);
  const RunOptions options{.duration_s = 0, .max_frames = frames, .free_run = false};
  for (auto _ : state) {
    std::string error;
    try {
      std::unique_ptr<Graph> graph = Graph::FromText(yaml, "bench", BenchCatalog());
      RunTime time;
      error = RunGraph(*graph, options, time);
      if (error.empty()) error = CheckCounts(*graph, frames);
      if (error.empty()) {
        const Stage* cross_producer = graph->FindStage("p2");
        LatencySummary cross;
        std::vector<EdgeLatency>& edges = EdgeLatencies()[RateLabel(rate_hz) + " a:" + wait_a];
        edges.clear();
        for (const auto& edge : graph->edges()) {
          const LatencySummary s = edge->metrics().latency_ns.Summarize();
          if (edge->producer == cross_producer) cross = s;
          edges.push_back({edge->name(), s});
        }
        SetLatencyCounters(state, time, graph->FindStage("sink")->metrics().latency_ns.Summarize(),
                           cross, graph->FindStage("src")->metrics().late_frames.Get());
      }
    } catch (const std::exception& e) {
      error = e.what();
    }
    if (!error.empty()) {
      state.SkipWithError(error.c_str());
      break;
    }
  }
}

/// The paced chain without the framework: a producer thread (deadline pacing, two
/// passes) and a consumer thread (spin, then park on an EventCount; three passes),
/// joined by one SpscRing. Latencies are measured as vtpipe does: `cross` at the pop,
/// `e2e` after the last pass.
void BM_HandWrittenLatency(benchmark::State& state, double rate_hz) {
  const std::int64_t frames = LatencyFrames(rate_hz);
  const std::int64_t period_ns = std::llround(1e9 / rate_hz);
  for (auto _ : state) {
    SpscRing<Message<BenchTick>> ring(kCapacity);
    EventCount consumer_wake;
    std::atomic<bool> producer_done{false};
    std::atomic<bool> give_up{false};
    auto e2e = std::make_unique<LatencyHistogram>();
    auto cross = std::make_unique<LatencyHistogram>();
    std::uint64_t late_frames = 0;
    std::int64_t count = 0;
    std::int64_t sum = 0;
    const Stopwatch stopwatch;
    const std::int64_t deadline_ns = stopwatch.start_ns() + kRunTimeoutNs;

    std::thread producer([&, deadline_ns] {
      prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);  // as the executor's threads
      std::int64_t next_ns = SteadyNowNs();
      Spinner spinner(deadline_ns);
      for (std::int64_t i = 0; i < frames && !give_up.load(std::memory_order_relaxed); ++i) {
        std::int64_t now = SteadyNowNs();
        while (now < next_ns) {
          if (next_ns - now > kSpinWindowNs) {
            std::this_thread::sleep_for(
                std::chrono::nanoseconds(next_ns - now - kSpinWindowNs / 2));
          } else {
            CpuPause();
          }
          now = SteadyNowNs();
        }
        const std::int64_t origin_ns = SteadyNowNs();
        const Message<BenchTick> message{PassThrough(PassThrough(BenchTick{i})),
                                         static_cast<std::uint64_t>(i), origin_ns, origin_ns};
        while (!ring.TryPush(message)) {
          if (!spinner.Spin()) {
            give_up.store(true, std::memory_order_relaxed);
            break;
          }
        }
        spinner.Reset();
        consumer_wake.NotifyIfWaiting();
        next_ns += period_ns;
        if (now - next_ns >= period_ns) {
          const std::int64_t missed = (now - next_ns) / period_ns;
          late_frames += static_cast<std::uint64_t>(missed);
          next_ns += missed * period_ns;
        }
      }
      producer_done.store(true, std::memory_order_release);
      consumer_wake.NotifyAll();
    });

    std::thread consumer([&, deadline_ns] {
      prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);
      Message<BenchTick> message;
      int idle_spins = 0;
      for (;;) {
        if (ring.TryPop(message)) {
          idle_spins = 0;
          cross->Record(SteadyNowNs() - message.origin_ns);
          sum += PassThrough(PassThrough(PassThrough(message.payload))).value;
          ++count;
          e2e->Record(SteadyNowNs() - message.origin_ns);
          continue;
        }
        if (producer_done.load(std::memory_order_acquire)) {
          if (ring.HasData()) continue;
          break;
        }
        if (SteadyNowNs() > deadline_ns) {
          give_up.store(true, std::memory_order_relaxed);
          break;
        }
        if (++idle_spins < kSpinsBeforePark) {
          CpuPause();
          continue;
        }
        const EventCount::Key key = consumer_wake.PrepareWait();
        if (ring.HasData() || producer_done.load(std::memory_order_acquire)) {
          consumer_wake.CancelWait(key);
          continue;
        }
        consumer_wake.Wait(key, kMaxParkNs);
        idle_spins = 0;
      }
    });
    producer.join();
    consumer.join();
    const RunTime time = stopwatch.Elapsed();
    if (count != frames || sum != ExpectedSum(frames)) {
      state.SkipWithError(give_up.load() ? "hand-written paced loop timed out"
                                         : "hand-written paced loop miscounted");
      break;
    }
    SetLatencyCounters(state, time, e2e->Summarize(), cross->Summarize(), late_frames);
  }
}

// ---- reporting -----------------------------------------------------------------------

/// Console output as usual, plus a copy of every run for the ratio table.
class CapturingReporter : public benchmark::ConsoleReporter {
 public:
  explicit CapturingReporter(bool color) : ConsoleReporter(color ? OO_ColorTabular : OO_Tabular) {}

  void ReportRuns(const std::vector<Run>& reports) override {
    for (const Run& run : reports) {
      if (run.run_type == Run::RT_Iteration) runs_[run.run_name.function_name] = run;
    }
    ConsoleReporter::ReportRuns(reports);
  }

  /// The named counter of the named benchmark; 0 when missing or failed.
  double Counter(const std::string& name, const std::string& counter) const {
    const auto run = runs_.find(name);
    if (run == runs_.end() || run->second.error_occurred) return 0.0;
    const auto value = run->second.counters.find(counter);
    return value == run->second.counters.end() ? 0.0 : static_cast<double>(value->second);
  }
  /// Real time per iteration in ns; 0 when missing or failed.
  double RealTimeNs(const std::string& name) const {
    const auto run = runs_.find(name);
    if (run == runs_.end() || run->second.error_occurred || run->second.iterations == 0) return 0.0;
    return run->second.real_accumulated_time * 1e9 / static_cast<double>(run->second.iterations);
  }

 private:
  std::map<std::string, Run> runs_;
};

constexpr const char* kOneGroup = "Throughput/OneGroup/";
constexpr const char* kTwoGroups = "Throughput/TwoGroups/";
constexpr const char* kClockName = "SteadyClockNow";

std::string LatencyName(double rate_hz, const char* runner) {
  return "Latency/" + RateLabel(rate_hz) + "/" + runner;
}
const double kLatencyRates[] = {2000, 20000};

double Ratio(double numerator, double denominator) {
  return denominator > 0.0 ? numerator / denominator : 0.0;
}

void PrintRow(const char* metric, double vtpipe, double baseline) {
  std::printf("%-34s %14.2f %14.2f %10.2f\n", metric, vtpipe, baseline, Ratio(vtpipe, baseline));
}

void PrintSummary(const CapturingReporter& reporter) {
  std::printf(
      "\nvtpipe vs hand-written, same process (ratio = vtpipe / hand-written; "
      "> 1: vtpipe costs more)\n");
  std::printf("%-34s %14s %14s %10s\n", "metric", "vtpipe", "hand-written", "ratio");
  const std::pair<const char*, const char*> kThroughput[] = {{kOneGroup, "direct"},
                                                             {kTwoGroups, "hand_written"}};
  for (const auto& [prefix, baseline] : kThroughput) {
    for (const char* counter : {"ns_per_msg", "min_ns_per_msg", "cpu_ns_per_msg", "cores"}) {
      const std::string metric =
          std::string(prefix).substr(std::string_view("Throughput/").size()) + counter;
      PrintRow(metric.c_str(), reporter.Counter(std::string(prefix) + "vtpipe", counter),
               reporter.Counter(std::string(prefix) + baseline, counter));
    }
  }
  // vtpipe_a_park: the same graph with the source's group on `wait: park`.
  for (const char* runner : {"vtpipe", "vtpipe_a_park"}) {
    for (const double rate : kLatencyRates) {
      for (const char* counter :
           {"p50_ns", "p99_ns", "p999_ns", "xedge_p50_ns", "xedge_p99_ns", "late", "cores"}) {
        const std::string metric =
            RateLabel(rate) + (std::string_view(runner) == "vtpipe" ? " " : " a:park ") + counter;
        PrintRow(metric.c_str(), reporter.Counter(LatencyName(rate, runner), counter),
                 reporter.Counter(LatencyName(rate, "hand_written"), counter));
      }
    }
  }
  const double clock_ns = reporter.RealTimeNs(kClockName);
  std::printf(
      "\nsteady_clock::now(): %.1f ns; vtpipe's one-group overhead is worth %.0f clock "
      "reads per message\n",
      clock_ns,
      Ratio(reporter.Counter(std::string(kOneGroup) + "vtpipe", "min_ns_per_msg") -
                reporter.Counter(std::string(kOneGroup) + "direct", "min_ns_per_msg"),
            clock_ns));
  {
    // Six edges carry each message: source → five passes → sink.
    constexpr int kHops = 6;
    const double one = reporter.Counter(std::string(kOneGroup) + "vtpipe", "min_ns_per_msg");
    const double direct = reporter.Counter(std::string(kOneGroup) + "direct", "min_ns_per_msg");
    const double per_hop = (one - direct) / kHops;
    std::printf(
        "\none group: %.1f ns per message, %.1f ns per hop (%d hops) beyond the plain loop's "
        "%.1f ns\n",
        one, per_hop, kHops, direct);
    std::printf("goal one-group <= 40 ns per hop: %.1f -> %s\n", per_hop,
                one > 0 && per_hop <= 40 ? "met" : "NOT met");
    const double two =
        Ratio(reporter.Counter(std::string(kTwoGroups) + "vtpipe", "ns_per_msg"),
              reporter.Counter(std::string(kTwoGroups) + "hand_written", "ns_per_msg"));
    std::printf("goal two groups <= 2x the hand-written two threads: %.2fx -> %s\n", two,
                two > 0 && two <= 2 ? "met" : "NOT met");
  }
  std::printf("\nvtpipe per-edge latency, origin → popped (ns)\n");
  std::printf("%-22s %-16s %10s %10s %10s %10s\n", "run", "edge", "p50", "p99", "p99.9", "max");
  for (const auto& [run, edges] : EdgeLatencies()) {
    for (const EdgeLatency& e : edges) {
      std::printf("%-22s %-16s %10llu %10llu %10llu %10llu\n", run.c_str(), e.edge.c_str(),
                  static_cast<unsigned long long>(e.summary.p50_ns),
                  static_cast<unsigned long long>(e.summary.p99_ns),
                  static_cast<unsigned long long>(e.summary.p999_ns),
                  static_cast<unsigned long long>(e.summary.max_ns));
    }
  }
  std::printf("(0.0 marks a benchmark that was filtered out or failed)\n");
}

void RegisterAll() {
  benchmark::RegisterBenchmark((std::string(kOneGroup) + "vtpipe").c_str(), BM_VtpipeChain,
                               /*two_groups=*/false)
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark((std::string(kOneGroup) + "direct").c_str(), BM_DirectLoop)
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark((std::string(kTwoGroups) + "vtpipe").c_str(), BM_VtpipeChain,
                               /*two_groups=*/true)
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark((std::string(kTwoGroups) + "hand_written").c_str(),
                               BM_HandWrittenTwoThreads)
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond);
  for (const double rate : kLatencyRates) {
    benchmark::RegisterBenchmark(LatencyName(rate, "vtpipe").c_str(), BM_VtpipeLatency, rate,
                                 std::string("spin_then_park"))
        ->Iterations(1)
        ->UseManualTime()
        ->Unit(benchmark::kMillisecond);
    // Diagnostic: the source's group parks at once instead of spinning first.
    benchmark::RegisterBenchmark(LatencyName(rate, "vtpipe_a_park").c_str(), BM_VtpipeLatency, rate,
                                 std::string("park"))
        ->Iterations(1)
        ->UseManualTime()
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(LatencyName(rate, "hand_written").c_str(), BM_HandWrittenLatency,
                                 rate)
        ->Iterations(1)
        ->UseManualTime()
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::RegisterBenchmark(kClockName, BM_SteadyClockNow);
}

}  // namespace
}  // namespace vtp

int main(int argc, char** argv) {
  // Our reporter replaces the library's, so it reads --benchmark_color itself (before
  // Initialize removes the flags).
  bool color = isatty(STDOUT_FILENO) != 0;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--benchmark_color=false" || arg == "--benchmark_color=no") color = false;
    if (arg == "--benchmark_color=true" || arg == "--benchmark_color=yes") color = true;
  }
  vtp::RegisterAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  vtp::CapturingReporter reporter(color);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  vtp::PrintSummary(reporter);
  benchmark::Shutdown();
  return 0;
}
