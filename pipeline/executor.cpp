#include "pipeline/executor.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <limits>
#include <string>

#include "pipeline/config_error.h"
#include "pipeline/cpu_pause.h"
#include "pipeline/realtime.h"
#include "pipeline/wake_margin.h"

namespace vtp {

namespace {

constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();
constexpr const char* kRtHint = "; see docs/runtime.md or run with --no-rt";
constexpr std::int64_t kSpinBeforeParkNs = 20'000;  // spin_then_park: spin this long idle
constexpr std::int64_t kSpinWindowNs = 20'000;      // spin, not park, this close to a deadline
constexpr std::int64_t kMaxParkNs = 50'000'000;     // re-check at least this often
constexpr std::int64_t kPollPeriodNs = 5'000'000;   // a `poll` group's sleep when idle
constexpr std::int64_t kMaxWakeMarginNs = 200'000;  // spin_then_park: never ask earlier
constexpr int kWakeMarginShare = 10;  // nor by more than 1/10 of the fastest paced period
// A producer that found a cross-group blocking edge full waits until this share of it is
// free again, then fills it in a burst (hysteresis): pushing one message per pop would
// keep both threads on the same cache lines for every message.
constexpr std::size_t kResumeRoomShare = 16;
// spin_then_park's idle spin doubles its pauses between polls up to this many (2.3 µs
// at this machine's 17.8 ns per pause), and keeps the level after progress until the
// group parks: a consumer that polls an empty cross-group edge at every pause holds the
// producer's index line and slows the very pushes it waits for, so the ring stays empty
// and every message crosses the cores alone. runtime_bench's two groups, quiet machine:
// 16 pauses, back to 1 at each progress, 234-239 ns per message; 64 kept, 195-201; 128
// kept, 186-187 (1.89-1.96x the hand-written pair); 256, 175-178 (docs/benchmarks.md).
constexpr int kMaxIdlePauses = 128;

std::int64_t SteadyNowNs() { return FastSteadyNowNs(); }

/// CPU time of the calling thread: what a spin costs, preemptions left out.
std::int64_t ThreadCpuNs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

}  // namespace

// Other groups' threads read a stage's `done` and its group's event count; the owning
// thread writes the per-call fields at every Process call. Each kind has cache lines of its
// own (and the structs a multiple of 128 bytes, against the adjacent-line prefetch), so
// that a consumer polling its producer's `done` does not take the line the producer
// writes at every message: runtime_bench's two groups, 547-562 ns per message with the
// two on one line, 238-243 ns apart (docs/benchmarks.md, fourth pass).
struct alignas(128) Executor::StageState {
  /// A `block` edge out of the stage: the room it needs before the stage may run.
  struct BlockingOutput {
    EdgeBase* edge = nullptr;
    std::size_t resume_room = 1;  // after it was found full (cross-group edges: a share)
    bool full = false;            // found full at the last check
  };
  // Set before the threads start, read-only after.
  Stage* stage = nullptr;
  GroupState* group = nullptr;
  bool is_source = false;
  bool data_paced = false;  // NextDeadlineNs() >= 0 after Start (Replay)
  std::int64_t period_ns = 0;
  std::vector<EdgeBase*> queue_inputs;  // the edges into its queue inputs
  std::vector<BlockingOutput> blocking_outputs;
  std::vector<const StageState*> upstream;  // producers of queue inputs
  std::vector<GroupState*> downstream_groups;
  // Written once, at the end; read by the consumers' threads.
  alignas(64) std::atomic<bool> done{false};
  // Written by the owning thread at every call.
  alignas(64) std::int64_t next_deadline_ns = 0;
  std::int64_t emitted = 0;
  int until_timed = 1;  // Process calls until the next timed one (the first is)
};

struct alignas(128) Executor::GroupState {
  StageGroup* group = nullptr;
  WaitStrategy wait = WaitStrategy::kSpinThenPark;
  int priority = 0;                 // SCHED_FIFO priority of the thread; 0: the default policy
  std::vector<StageState*> states;  // topological order
  // Read by other groups' producers and consumers at every push and pop.
  alignas(64) EventCount wake;
  // Written by the group's own thread.
  alignas(64) WakeMargin wake_margin{kSpinWindowNs / 2, kMaxWakeMarginNs};
  std::int64_t spin_since_ns = -1;    // spinning toward a deadline since then
  StageState* spin_source = nullptr;  // whose deadline
  int idle_pauses = 1;                // pauses per poll in the idle spin (backs off)
};

Executor::Executor(Graph& graph, RunOptions options) : graph_(graph), options_(options) {
  if (graph.clock_mode() != ClockMode::kRealtime) {  // simulated or replay: lockstep
    auto sim = std::make_unique<SimulatedClock>(graph.clock_mode() == ClockMode::kReplay);
    sim_clock_ = sim.get();
    clock_ = std::move(sim);
  } else {
    clock_ = std::make_unique<SteadyClock>();
  }
  duration_ns_ = static_cast<std::int64_t>(options.duration_s * 1e9);
  timing_every_ = options.timing_every > 0 ? options.timing_every
                  : sim_clock_ != nullptr  ? 1
                                           : kDefaultTimingEvery;
  graph.SetClock(clock_.get());

  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  unsigned spinning = 0;
  for (StageGroup& g : graph.groups()) {
    auto state = std::make_unique<GroupState>();
    state->group = &g;
    state->wait = g.config.wait;
    const bool rt_asked = g.config.priority > 0 || g.config.lock_memory;
    if (rt_asked && options.no_rt) {
      notes_.push_back("group '" + g.config.name + "': --no-rt: priority and lock_memory ignored");
    } else if (rt_asked && graph.clock_mode() != ClockMode::kRealtime) {
      notes_.push_back("group '" + g.config.name +
                       "': priority and lock_memory ignored under clock " +
                       std::string(ClockModeName(graph.clock_mode())) + " (one thread)");
    } else {
      state->priority = g.config.priority;
      lock_memory_ = lock_memory_ || g.config.lock_memory;
    }
    if (state->wait == WaitStrategy::kSpin && ++spinning > cores) {
      state->wait = WaitStrategy::kSpinThenPark;
      notes_.push_back("group '" + g.config.name + "': wait spin → spin_then_park (" +
                       std::to_string(cores) + " cores; never spin more threads than cores)");
    }
    groups_.push_back(std::move(state));
  }
  for (Stage* stage : graph.stages()) {
    auto s = std::make_unique<StageState>();
    s->stage = stage;
    s->group = groups_[static_cast<std::size_t>(graph.GroupOf(stage))].get();
    stage->set_wake(&s->group->wake);
    s->is_source = stage->is_source();
    s->period_ns = std::max<std::int64_t>(stage->period_ns(), 0);
    for (InputPortBase* in : stage->inputs()) {
      if (in->connected() && in->mode() == InputMode::kQueue) s->queue_inputs.push_back(in->edge());
    }
    s->group->states.push_back(s.get());
    if (s->is_source && s->period_ns > 0) {
      GroupState& g = *s->group;
      const std::int64_t max = std::min(g.wake_margin.max_ns(), s->period_ns / kWakeMarginShare);
      g.wake_margin = WakeMargin(std::min(kSpinWindowNs / 2, max), max);
    }
    states_.push_back(std::move(s));
  }
  auto state_of = [&](const Stage* stage) {
    for (auto& s : states_) {
      if (s->stage == stage) return s.get();
    }
    return static_cast<StageState*>(nullptr);
  };
  for (auto& s : states_) {
    for (EdgeBase* in : s->queue_inputs) s->upstream.push_back(state_of(in->producer));
    for (OutputPortBase* out : s->stage->outputs()) {
      for (EdgeBase* e : out->edges()) {
        StageState* consumer = state_of(e->consumer);
        // Under the simulated clock every stage runs on one thread.
        const bool same = sim_clock_ != nullptr || consumer->group == s->group;
        // Within one thread the consumer drains the edge in the same pass: no hysteresis.
        const std::size_t resume =
            same ? 1 : std::max<std::size_t>(e->capacity() / kResumeRoomShare, 1);
        e->SetWakeups(&consumer->group->wake, &s->group->wake, same, &aborting_, resume);
        if (e->overflow() == Overflow::kBlock) s->blocking_outputs.push_back({e, resume, false});
        if (std::find(s->downstream_groups.begin(), s->downstream_groups.end(), consumer->group) ==
            s->downstream_groups.end()) {
          s->downstream_groups.push_back(consumer->group);
        }
      }
    }
  }
}

Executor::~Executor() {
  if (started_ && !joined_) {
    RequestStop();
    Join();
  }
}

void Executor::PrepareRealtime() {
  for (auto& g : groups_) {
    if (g->priority <= 0) continue;
    const std::string why = FifoRefusal(g->priority);
    if (!why.empty())
      throw ConfigError("", "group '" + g->group->config.name + "': " + why + kRtHint);
  }
  if (!lock_memory_) return;
  if (const std::string why = LockAllMemory(); !why.empty()) {
    std::string who;
    for (auto& g : groups_) {
      if (g->group->config.lock_memory) {
        who += (who.empty() ? "'" : ", '") + g->group->config.name + "'";
      }
    }
    throw ConfigError("", "group " + who + ": " + why + kRtHint);
  }
  memory_locked_ = true;
}

void Executor::Start() {
  VTP_CHECK(!started_);
  PrepareRealtime();  // before any stage or thread starts
  for (std::size_t i = 0; i < states_.size(); ++i) {
    Stage& stage = *states_[i]->stage;
    try {
      stage.Start();
    } catch (const std::exception& e) {
      // Give the stages already started their Stop, then report this one.
      for (std::size_t j = i; j-- > 0;) {
        try {
          states_[j]->stage->Stop();
        } catch (const std::exception&) {
        }
      }
      if (memory_locked_) munlockall();
      memory_locked_ = false;
      const auto* config = dynamic_cast<const ConfigError*>(&e);
      throw ConfigError(config ? config->field() : "", "stage '" + stage.name() + "': " + e.what());
    }
  }
  started_ = true;
  for (auto& s : states_) s->data_paced = s->is_source && s->stage->NextDeadlineNs() >= 0;
  if (sim_clock_ != nullptr && sim_clock_->replay()) {
    // `clock: replay`: time starts at the earliest recorded timestamp.
    std::int64_t first = kNever;
    for (auto& s : states_) {
      if (s->data_paced) first = std::min(first, s->stage->NextDeadlineNs());
    }
    if (first != kNever) sim_clock_->Set(first);
  }
  start_ns_ = clock_->NowNs();
  for (auto& s : states_) {
    s->next_deadline_ns = s->data_paced ? s->stage->NextDeadlineNs() : start_ns_;
  }
  if (sim_clock_ != nullptr) {
    running_groups_.store(1, std::memory_order_release);
    threads_.emplace_back([this] { RunSimulated(); });
    return;
  }
  running_groups_.store(static_cast<int>(groups_.size()), std::memory_order_release);
  for (auto& g : groups_) {
    threads_.emplace_back([this, group = g.get()] { RunGroup(*group); });
    const int cpu = g->group->config.cpu;
    if (cpu >= 0) {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(cpu, &set);
      if (pthread_setaffinity_np(threads_.back().native_handle(), sizeof set, &set) != 0) {
        notes_.push_back("group '" + g->group->config.name + "': cannot pin to cpu " +
                         std::to_string(cpu) + "; running unpinned");
      }
    }
  }
}

void Executor::RequestStop() {
  stop_sources_.store(true, std::memory_order_release);
  for (auto& g : groups_) g->wake.NotifyAll();
}

bool Executor::WaitFor(std::int64_t timeout_ns) {
  const std::int64_t until = SteadyNowNs() + timeout_ns;
  while (!finished()) {
    if (SteadyNowNs() >= until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

void Executor::Join() {
  if (joined_) return;
  for (std::thread& t : threads_) t.join();
  joined_ = true;
  for (Stage* stage : graph_.stages()) {
    try {
      stage->Stop();
    } catch (const std::exception& e) {
      Fail(*stage, std::string("in Stop: ") + e.what());
    }
  }
  if (memory_locked_) munlockall();  // the run is over: the process's memory is its own again
  memory_locked_ = false;
}

std::optional<StageFailure> Executor::failure() const {
  std::lock_guard<std::mutex> lock(failure_mutex_);
  return failure_;
}

void Executor::Fail(const Stage& stage, const std::string& message) {
  {
    std::lock_guard<std::mutex> lock(failure_mutex_);
    if (!failure_) failure_ = StageFailure{stage.name(), message};
  }
  aborting_.store(true, std::memory_order_release);
  for (auto& g : groups_) g->wake.NotifyAll();
}

void Executor::Invoke(StageState& s, std::int64_t steady_start_ns) {
  // A timed call reads the clock before and after Process and records its duration and
  // its messages' latencies; the others read it only for their messages' stamps.
  Stage& stage = *s.stage;
  const bool timed = --s.until_timed <= 0;
  if (timed) s.until_timed = timing_every_;
  stage.set_timed(timed);
  std::int64_t t0 = -1;
  if (timed) {
    t0 = steady_start_ns >= 0 ? steady_start_ns : SteadyNowNs();
    stage.set_process_start_ns(sim_clock_ ? sim_clock_->NowNs() : t0);
  }
  try {
    stage.Process();
  } catch (const std::exception& e) {
    Fail(stage, e.what());
  } catch (...) {
    Fail(stage, "unknown exception");
  }
  StageMetrics& m = stage.metrics();
  m.processed.Add();
  if (!timed) return;
  const std::int64_t t1 = SteadyNowNs();
  m.process_ns.Record(t1 - t0);
  if (stage.outputs().empty() && stage.last_read_origin_ns() >= 0) {
    m.latency_ns.RecordSince(sim_clock_ ? sim_clock_->NowNs() : t1, stage.last_read_origin_ns());
  }
}

void Executor::MarkDone(StageState& s) {
  s.done.store(true, std::memory_order_release);
  for (GroupState* g : s.downstream_groups) g->wake.NotifyIfWaiting();
}

bool Executor::Ready(StageState& s) {
  for (StageState::BlockingOutput& out : s.blocking_outputs) {
    const bool full = !out.edge->HasRoomFor(out.full ? out.resume_room : 1);
    // Written only when it changes: the vector's heap block may share a cache line with
    // what another thread reads.
    if (full != out.full) out.full = full;
    if (full) return false;
  }
  return true;
}

bool Executor::SourceShouldEnd(const StageState& s, std::int64_t now) const {
  return stop_sources_.load(std::memory_order_acquire) || s.stage->end_of_stream() ||
         (options_.max_frames > 0 && s.emitted >= options_.max_frames) ||
         (duration_ns_ > 0 && now - start_ns_ >= duration_ns_);
}

bool Executor::StepSource(StageState& s, std::int64_t& next_deadline, std::int64_t& pass_now) {
  // One clock reading serves every source of a pass until a stage runs.
  if (pass_now < 0) pass_now = clock_->NowNs();
  const std::int64_t now = pass_now;
  if (SourceShouldEnd(s, now)) {
    MarkDone(s);
    return true;
  }
  const bool paced = (s.period_ns > 0 || s.data_paced) && !options_.free_run;
  const bool early = paced && now < s.next_deadline_ns;
  if (early && !s.stage->process_requested()) {
    next_deadline = std::min(next_deadline, s.next_deadline_ns);
    return false;
  }
  if (!Ready(s)) return false;
  s.stage->TakeProcessRequest();
  Invoke(s, sim_clock_ ? -1 : now);
  ++s.emitted;
  if (early) {  // asked for (RequestProcess): the period's deadline stays
    next_deadline = std::min(next_deadline, s.next_deadline_ns);
  } else if (paced && s.data_paced) {
    s.next_deadline_ns = std::max(s.stage->NextDeadlineNs(), s.next_deadline_ns);
    next_deadline = std::min(next_deadline, s.next_deadline_ns);
  } else if (paced) {
    s.next_deadline_ns += s.period_ns;
    if (now - s.next_deadline_ns >= s.period_ns) {
      // More than a whole period behind: count the deadlines missed, keep the phase.
      const std::int64_t missed = (now - s.next_deadline_ns) / s.period_ns;
      s.stage->metrics().late_frames.Add(static_cast<std::uint64_t>(missed));
      s.next_deadline_ns += missed * s.period_ns;
    }
    next_deadline = std::min(next_deadline, s.next_deadline_ns);
  }
  return true;
}

bool Executor::StepStage(StageState& s) {
  int n = 0;
  auto has_data = [&s] {
    for (EdgeBase* in : s.queue_inputs) {
      if (in->HasData()) return true;
    }
    return false;
  };
  while (n < options_.batch && has_data() && Ready(s)) {
    Invoke(s, -1);
    ++n;
    if (aborting_.load(std::memory_order_relaxed)) return true;
  }
  if (n > 0) return true;
  // Done when every producer is done and nothing is left: read the producers' flags
  // first, so that what they pushed before finishing is seen by has_data().
  for (const StageState* up : s.upstream) {
    if (!up->done.load(std::memory_order_acquire)) return false;
  }
  if (has_data()) return false;
  MarkDone(s);
  return true;
}

bool Executor::GroupHasWork(GroupState& group) {
  if (aborting_.load(std::memory_order_acquire)) return true;
  const bool stopping = stop_sources_.load(std::memory_order_acquire);
  const std::int64_t now = clock_->NowNs();
  for (StageState* s : group.states) {
    if (s->done.load(std::memory_order_relaxed)) continue;
    if (s->is_source) {
      if (stopping) return true;  // it has to mark itself done
      const bool due = options_.free_run || (s->period_ns == 0 && !s->data_paced) ||
                       now >= s->next_deadline_ns || s->stage->process_requested();
      if ((due && Ready(*s)) || SourceShouldEnd(*s, now)) return true;
      continue;
    }
    bool upstream_done = true;
    for (const StageState* up : s->upstream) {
      upstream_done = upstream_done && up->done.load(std::memory_order_acquire);
    }
    if (upstream_done) return true;
    for (EdgeBase* in : s->queue_inputs) {
      if (in->HasData() && Ready(*s)) return true;
    }
  }
  return false;
}

void Executor::Idle(GroupState& group, std::int64_t next_deadline, std::int64_t& idle_since_ns) {
  if (group.wait == WaitStrategy::kSpin) {
    CpuPause();
    return;
  }
  const std::int64_t now = clock_->NowNs();
  if (idle_since_ns < 0) idle_since_ns = now;
  const std::int64_t until_deadline = next_deadline == kNever ? kNever : next_deadline - now;
  if (group.wait == WaitStrategy::kPoll) {
    // Never parks on the event count, so no producer pays a wake-up for this group.
    if (until_deadline <= 0) return;
    std::this_thread::sleep_for(
        std::chrono::nanoseconds(std::min<std::int64_t>(kPollPeriodNs, until_deadline)));
    idle_since_ns = -1;
    return;
  }
  const bool learns = group.wait == WaitStrategy::kSpinThenPark && until_deadline != kNever;
  const std::int64_t margin = group.wake_margin.margin_ns();
  if (learns && until_deadline <= margin) {  // spin the last stretch to the deadline
    if (group.spin_since_ns < 0) {
      group.spin_since_ns = ThreadCpuNs();
      group.spin_source = EarliestSource(group);
    }
    CpuPause();
    return;
  }
  if (group.wait == WaitStrategy::kSpinThenPark && now - idle_since_ns < kSpinBeforeParkNs) {
    for (int i = 0; i < group.idle_pauses; ++i) CpuPause();
    group.idle_pauses = std::min(group.idle_pauses * 2, kMaxIdlePauses);
    return;
  }
  if (until_deadline <= 0) return;
  const EventCount::Key key = group.wake.PrepareWait();
  if (GroupHasWork(group)) {
    group.wake.CancelWait(key);
    return;
  }
  // spin_then_park asks to be woken the learned margin early; park a little early, then
  // parks again in short time-outs until the deadline.
  const std::int64_t early = learns ? margin : kSpinWindowNs / 2;
  const std::int64_t timeout = std::max<std::int64_t>(
      std::min(kMaxParkNs, until_deadline == kNever ? kMaxParkNs : until_deadline - early), 1000);
  group.wake.Wait(key, timeout);
  group.idle_pauses = 1;  // after a park a message is rare: poll at once again
  if (learns && timeout < kMaxParkNs) {
    const std::int64_t overshoot = clock_->NowNs() - (now + timeout);
    if (overshoot >= 0) group.wake_margin.Observe(overshoot);  // else woken by a producer
  }
  idle_since_ns = -1;
}

Executor::StageState* Executor::EarliestSource(GroupState& group) {
  StageState* earliest = nullptr;
  for (StageState* s : group.states) {
    if (!s->is_source || s->done.load(std::memory_order_relaxed)) continue;
    if (earliest == nullptr || s->next_deadline_ns < earliest->next_deadline_ns) earliest = s;
  }
  return earliest;
}

void Executor::EndSpin(GroupState& group) {
  if (group.spin_since_ns < 0) return;
  if (group.spin_source != nullptr) {
    StageMetrics& m = group.spin_source->stage->metrics();
    m.wake_spin_ns.Add(
        static_cast<std::uint64_t>(std::max<std::int64_t>(ThreadCpuNs() - group.spin_since_ns, 0)));
    m.wake_margin_ns.Set(static_cast<std::uint64_t>(group.wake_margin.margin_ns()));
  }
  group.spin_since_ns = -1;
  group.spin_source = nullptr;
}

void Executor::RunGroup(GroupState& group) {
  prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);  // park timeouts need µs precision
  if (group.priority > 0 && !group.states.empty()) {
    // Here, not from Start: the first Process already runs at the priority. Start
    // checked that it is permitted, so this fails only if the limits changed since.
    if (const std::string why = RunCallingThreadFifo(group.priority); !why.empty()) {
      Fail(*group.states.front()->stage, "group '" + group.group->config.name + "': " + why);
    }
  }
  std::int64_t idle_since_ns = -1;
  while (!aborting_.load(std::memory_order_acquire)) {
    bool progress = false;
    bool all_done = true;
    std::int64_t next_deadline = kNever;
    std::int64_t now = -1;  // read by the first source of the pass, kept until a stage runs
    for (StageState* s : group.states) {
      if (s->done.load(std::memory_order_relaxed)) continue;
      if (s->is_source ? StepSource(*s, next_deadline, now) : StepStage(*s)) {
        progress = true;
        now = -1;
      }
      all_done = all_done && s->done.load(std::memory_order_relaxed);
    }
    if (all_done) break;
    if (progress) {
      EndSpin(group);
      idle_since_ns = -1;
      continue;
    }
    Idle(group, next_deadline, idle_since_ns);
  }
  running_groups_.fetch_sub(1, std::memory_order_acq_rel);
}

void Executor::RunSimulated() {
  // One thread, lockstep: drain everything downstream, then advance simulated time to
  // the earliest source deadline (ties in topological order) and step that source.
  std::vector<StageState*> order;
  for (auto& s : states_) order.push_back(s.get());
  for (;;) {
    bool progress = true;
    while (progress && !aborting_.load(std::memory_order_relaxed)) {
      progress = false;
      for (StageState* s : order) {
        if (!s->is_source && !s->done.load(std::memory_order_relaxed)) progress |= StepStage(*s);
      }
    }
    if (aborting_.load(std::memory_order_relaxed)) break;
    StageState* next = nullptr;
    for (StageState* s : order) {
      if (!s->is_source || s->done.load(std::memory_order_relaxed)) continue;
      if (next == nullptr || s->next_deadline_ns < next->next_deadline_ns) next = s;
    }
    if (next == nullptr) {
      bool all_done = true;
      for (StageState* s : order) all_done = all_done && s->done.load(std::memory_order_relaxed);
      if (all_done) break;
      continue;  // the drain above marks the rest done
    }
    sim_clock_->Set(std::max(sim_clock_->NowNs(), next->next_deadline_ns));
    if (SourceShouldEnd(*next, sim_clock_->NowNs())) {
      MarkDone(*next);
      continue;
    }
    if (!Ready(*next)) {
      Fail(*next->stage,
           "a blocking edge is full and nothing downstream can run "
           "(simulated clock): raise its capacity or use a latest input");
      break;
    }
    Invoke(*next, -1);
    ++next->emitted;
    if (next->data_paced) {
      next->next_deadline_ns = std::max(next->stage->NextDeadlineNs(), next->next_deadline_ns);
    } else {
      next->next_deadline_ns += std::max<std::int64_t>(next->period_ns, 1);
    }
  }
  running_groups_.fetch_sub(1, std::memory_order_acq_rel);
}

}  // namespace vtp
