#pragma once
/// @file
/// Runs a graph: one thread per group in realtime, or the whole graph in one thread in
/// lockstep with simulated time (`clock: simulated`), which makes a run reproducible
/// bit for bit.
///
/// Shutdown is graceful: RequestStop() stops the sources, every stage drains what is
/// queued, then Stop() flushes each stage. A stage that throws stops the graph at once
/// (no drain); failure() names it.

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "pipeline/clock.h"
#include "pipeline/event_count.h"
#include "pipeline/graph.h"

namespace vtp {

struct RunOptions {
  double duration_s = 0;        ///< stop the sources after this much graph time; 0: never
  std::int64_t max_frames = 0;  ///< each source ends after this many frames; 0: no limit
  bool free_run = false;        ///< sources ignore their period (throughput benchmarks)
  int batch = 32;               ///< messages a stage handles before the next stage runs
  bool no_rt = false;           ///< ignore the groups' `priority` and `lock_memory` (`--no-rt`)
  /// Time every Nth Process call of each stage (its duration and its messages' latencies
  /// go into the histograms; counts stay exact). 0: every call under a simulated or
  /// replayed clock, kDefaultTimingEvery in real time.
  int timing_every = 0;
};

/// Real-time runs time one Process call in this many (RunOptions::timing_every).
inline constexpr int kDefaultTimingEvery = 16;

struct StageFailure {
  std::string stage;
  std::string message;
};

class Executor {
 public:
  Executor(Graph& graph, RunOptions options);
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  /// Checks that the groups' `priority` and `lock_memory` are permitted and locks the
  /// memory (a ConfigError naming the group and the reason if not, before any stage or
  /// thread starts), starts every stage (a ConfigError from Start propagates, naming the
  /// stage), then the threads, each group's at its SCHED_FIFO priority.
  void Start();
  /// Stops the sources; the graph drains and the threads end. Any thread may call it.
  void RequestStop();
  /// Waits up to `timeout_ns` for the threads to end; true when they have.
  bool WaitFor(std::int64_t timeout_ns);
  /// Waits for the threads, then calls Stop() on every stage. Idempotent.
  void Join();

  bool finished() const { return running_groups_.load(std::memory_order_acquire) == 0; }
  std::optional<StageFailure> failure() const;
  const Clock& clock() const { return *clock_; }
  /// Graph time since Start.
  std::int64_t ElapsedNs() const { return clock_->NowNs() - start_ns_; }
  /// Things the executor changed or could not do (e.g. CPU pinning), for the user.
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  struct StageState;
  struct GroupState;

  void RunGroup(GroupState& group);
  void RunSimulated();
  /// `now` is the pass's clock reading, or -1 to read it (and keep it for the pass).
  bool StepSource(StageState& s, std::int64_t& next_deadline, std::int64_t& now);
  bool StepStage(StageState& s);
  bool Ready(StageState& s);
  bool GroupHasWork(GroupState& group);
  void Idle(GroupState& group, std::int64_t next_deadline, std::int64_t& idle_since_ns);
  /// The group's source with the earliest deadline, or nullptr.
  StageState* EarliestSource(GroupState& group);
  /// The group made progress: ends a spin toward a deadline, counting it for its source.
  void EndSpin(GroupState& group);
  /// Runs one Process call, timed; `steady_start_ns` is a clock reading just taken, or -1.
  void Invoke(StageState& s, std::int64_t steady_start_ns);
  void MarkDone(StageState& s);
  void Fail(const Stage& stage, const std::string& message);
  bool SourceShouldEnd(const StageState& s, std::int64_t now) const;
  /// Start's first step: the real-time checks, then mlockall.
  void PrepareRealtime();

  Graph& graph_;
  RunOptions options_;
  std::unique_ptr<Clock> clock_;
  SimulatedClock* sim_clock_ = nullptr;
  std::vector<std::unique_ptr<StageState>> states_;
  std::vector<std::unique_ptr<GroupState>> groups_;
  std::vector<std::thread> threads_;
  std::atomic<bool> stop_sources_{false};
  std::atomic<bool> aborting_{false};
  std::atomic<int> running_groups_{0};
  std::int64_t start_ns_ = 0;
  std::int64_t duration_ns_ = 0;
  int timing_every_ = 1;
  bool joined_ = false;
  bool started_ = false;
  bool lock_memory_ = false;    // some group asked for it (and it applies)
  bool memory_locked_ = false;  // this executor called mlockall; Join undoes it
  mutable std::mutex failure_mutex_;
  std::optional<StageFailure> failure_;
  std::vector<std::string> notes_;
};

}  // namespace vtp
