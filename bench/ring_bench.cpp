/// @file
/// vtp::SpscRing against its peers: boost::lockfree::spsc_queue and a mutex +
/// condition_variable bounded queue. Two-thread throughput (8-byte and 1 KiB items)
/// and ping-pong round-trip latency, each item by item and (throughput) in batches of
/// kBatchSize; after the runs, a table of ratios.
///
/// With two or more usable CPUs, every benchmark pins its partner thread (consumer or
/// echo) to one CPU and the benchmark thread to another (the first two CPUs of the
/// process's affinity mask, normally CPU 0 for the benchmark thread and CPU 1 for the
/// partner), restoring the benchmark thread's mask afterwards, so that all three queues
/// are measured the same way. The table header says whether pinning was applied.
///
/// The lock-free queues busy-wait with a pause instruction (the intended setting is one
/// core per side). Every wait has a deadline, so a broken queue fails the benchmark
/// with an error instead of hanging it; after long unsuccessful spins the waiter also
/// yields, so an oversubscribed machine still makes progress.
///
/// Unless the command line sets --benchmark_repetitions, each benchmark runs
/// kDefaultRepetitions times in random interleaved order (vtp, boost and mutex rounds
/// mixed) and the table uses the medians: on a shared VM the two spinning threads' speed
/// drifts by ±40 % within seconds, and a peer measured right after vtp saw another
/// machine than vtp did.

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <benchmark/benchmark.h>
#include <boost/lockfree/spsc_queue.hpp>

#include "pipeline/cpu_pause.h"
#include "pipeline/ring_buffer.h"

namespace vtp {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::size_t kQueueCapacity = 1024;
constexpr std::int64_t kItems8PerIteration = std::int64_t{1} << 20;
constexpr std::int64_t kItems1KiBPerIteration = std::int64_t{1} << 17;
constexpr int kRoundTripsPerIteration = 1 << 12;
// Batch benchmarks: the producer pushes kBatchSize items at a time, the consumer pops
// up to kBatchSize at a time.
constexpr std::size_t kBatchSize = 32;
static_assert(kItems8PerIteration % kBatchSize == 0);
static_assert(kItems1KiBPerIteration % kBatchSize == 0);
constexpr std::size_t kMaxLatencySamples = std::size_t{1} << 20;
// Generous: an iteration takes milliseconds; only a broken queue gets near this.
constexpr std::chrono::seconds kWaitDeadline{20};

struct Item8 {
  std::uint64_t seq = 0;
};
static_assert(sizeof(Item8) == 8);

struct Item1KiB {
  std::uint64_t seq = 0;
  std::array<std::byte, 1016> payload{};
};
static_assert(sizeof(Item1KiB) == 1024);

/// Busy-wait step with a deadline and an abort flag, checked every 1024 spins.
class Spinner {
 public:
  Spinner(Clock::time_point deadline, const std::atomic<bool>& abort)
      : deadline_(deadline), abort_(abort) {}

  /// Pauses once; false when the wait must give up.
  bool Spin() {
    CpuPause();
    if ((++spins_ & 1023) != 0) return true;
    if (abort_.load(std::memory_order_relaxed) || Clock::now() > deadline_) return false;
    // Past ~1 ms of spinning the other side is probably not running (oversubscribed
    // machine): from then on give the core away now and then.
    if (spins_ >= (1 << 14)) std::this_thread::yield();
    return true;
  }

 private:
  const Clock::time_point deadline_;
  const std::atomic<bool>& abort_;
  std::uint64_t spins_ = 0;
};

// ---- CPU pinning ---------------------------------------------------------------------

/// The two CPUs the threads of a benchmark run on, chosen once from the process's
/// affinity mask at startup: the benchmark thread on `bench_cpu`, its partner on
/// `partner_cpu`. Disabled with fewer than two usable CPUs.
struct PinningPlan {
  bool enabled = false;
  int bench_cpu = -1;
  int partner_cpu = -1;
  int usable_cpus = 0;
};

PinningPlan& Plan() {
  static PinningPlan plan;
  return plan;
}

/// Pinning calls that failed (the benchmark then ran with that thread unpinned).
std::atomic<int> g_pin_failures{0};

void InitPinningPlan() {
  PinningPlan& plan = Plan();
  cpu_set_t mask;
  CPU_ZERO(&mask);
  if (pthread_getaffinity_np(pthread_self(), sizeof(mask), &mask) != 0) return;
  plan.usable_cpus = CPU_COUNT(&mask);
  if (plan.usable_cpus < 2) return;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (!CPU_ISSET(cpu, &mask)) continue;
    if (plan.bench_cpu < 0) {
      plan.bench_cpu = cpu;
    } else {
      plan.partner_cpu = cpu;
      break;
    }
  }
  plan.enabled = plan.partner_cpu >= 0;
}

bool PinCurrentThreadTo(int cpu) {
  cpu_set_t mask;
  CPU_ZERO(&mask);
  CPU_SET(cpu, &mask);
  if (pthread_setaffinity_np(pthread_self(), sizeof(mask), &mask) == 0) return true;
  g_pin_failures.fetch_add(1, std::memory_order_relaxed);
  return false;
}

/// First thing the consumer/echo thread does: move to the partner CPU.
void PinPartnerThread() {
  if (Plan().enabled) PinCurrentThreadTo(Plan().partner_cpu);
}

/// For the lifetime of a benchmark run: the benchmark thread on the benchmark CPU,
/// then back to its original mask. Construct it before starting the partner thread
/// (which then starts on the benchmark CPU, never on the partner's, and moves itself)
/// and let it outlive the join.
class ScopedBenchThreadPin {
 public:
  ScopedBenchThreadPin() {
    if (!Plan().enabled) return;
    CPU_ZERO(&original_);
    if (pthread_getaffinity_np(pthread_self(), sizeof(original_), &original_) != 0) {
      g_pin_failures.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    saved_ = true;
    PinCurrentThreadTo(Plan().bench_cpu);
  }
  ~ScopedBenchThreadPin() {
    if (saved_ && pthread_setaffinity_np(pthread_self(), sizeof(original_), &original_) != 0) {
      g_pin_failures.fetch_add(1, std::memory_order_relaxed);
    }
  }
  ScopedBenchThreadPin(const ScopedBenchThreadPin&) = delete;
  ScopedBenchThreadPin& operator=(const ScopedBenchThreadPin&) = delete;

 private:
  cpu_set_t original_;
  bool saved_ = false;
};

// ---- the three queues behind one interface ------------------------------------------
// Push/Pop wait (spin or block) until done; false when the deadline passed or `abort`
// was raised. PushBatch waits until all `count` items are in (pushing whatever fits at
// each attempt); PopBatch waits until at least one item is there and takes up to `max`,
// returning how many (0: deadline or abort). Wake() releases a blocked waiter so that
// it can observe `abort`.

template <class T>
class VtpQueue {
 public:
  static constexpr const char* kName = "vtp";

  bool Push(const T& item, Clock::time_point deadline, const std::atomic<bool>& abort) {
    if (ring_.TryPush(item)) return true;
    Spinner spinner(deadline, abort);
    while (!ring_.TryPush(item)) {
      if (!spinner.Spin()) return false;
    }
    return true;
  }
  bool Pop(T& item, Clock::time_point deadline, const std::atomic<bool>& abort) {
    if (ring_.TryPop(item)) return true;
    Spinner spinner(deadline, abort);
    while (!ring_.TryPop(item)) {
      if (!spinner.Spin()) return false;
    }
    return true;
  }
  // TryPushBatch moves from the items; the benchmark's items are trivially copyable,
  // so they are left intact, as with boost's copying push.
  bool PushBatch(T* items, std::size_t count, Clock::time_point deadline,
                 const std::atomic<bool>& abort) {
    std::size_t done = ring_.TryPushBatch(std::span<T>(items, count));
    if (done == count) return true;
    Spinner spinner(deadline, abort);
    for (;;) {
      done += ring_.TryPushBatch(std::span<T>(items + done, count - done));
      if (done == count) return true;
      if (!spinner.Spin()) return false;
    }
  }
  std::size_t PopBatch(T* out, std::size_t max, Clock::time_point deadline,
                       const std::atomic<bool>& abort) {
    std::size_t n = ring_.TryPopBatch(std::span<T>(out, max));
    if (n != 0) return n;
    Spinner spinner(deadline, abort);
    while ((n = ring_.TryPopBatch(std::span<T>(out, max))) == 0) {
      if (!spinner.Spin()) return 0;
    }
    return n;
  }
  void Wake() {}

 private:
  SpscRing<T> ring_{kQueueCapacity};
};

template <class T>
class BoostQueue {
 public:
  static constexpr const char* kName = "boost";

  bool Push(const T& item, Clock::time_point deadline, const std::atomic<bool>& abort) {
    if (queue_.push(item)) return true;
    Spinner spinner(deadline, abort);
    while (!queue_.push(item)) {
      if (!spinner.Spin()) return false;
    }
    return true;
  }
  bool Pop(T& item, Clock::time_point deadline, const std::atomic<bool>& abort) {
    if (queue_.pop(item)) return true;
    Spinner spinner(deadline, abort);
    while (!queue_.pop(item)) {
      if (!spinner.Spin()) return false;
    }
    return true;
  }
  bool PushBatch(const T* items, std::size_t count, Clock::time_point deadline,
                 const std::atomic<bool>& abort) {
    std::size_t done = queue_.push(items, count);
    if (done == count) return true;
    Spinner spinner(deadline, abort);
    for (;;) {
      done += queue_.push(items + done, count - done);
      if (done == count) return true;
      if (!spinner.Spin()) return false;
    }
  }
  std::size_t PopBatch(T* out, std::size_t max, Clock::time_point deadline,
                       const std::atomic<bool>& abort) {
    std::size_t n = queue_.pop(out, max);
    if (n != 0) return n;
    Spinner spinner(deadline, abort);
    while ((n = queue_.pop(out, max)) == 0) {
      if (!spinner.Spin()) return 0;
    }
    return n;
  }
  void Wake() {}

 private:
  // Compile-time capacity: holds exactly kQueueCapacity elements, like SpscRing.
  boost::lockfree::spsc_queue<T, boost::lockfree::capacity<kQueueCapacity>> queue_;
};

/// The textbook bounded blocking queue: a fixed ring under one mutex, one condition
/// variable per direction, notifying only when the other side is (or may be) asleep.
template <class T>
class MutexQueue {
 public:
  static constexpr const char* kName = "mutex";

  MutexQueue() : slots_(kQueueCapacity) {}

  bool Push(const T& item, Clock::time_point deadline, const std::atomic<bool>& abort) {
    std::unique_lock<std::mutex> lock(mutex_);
    while (size_ == slots_.size()) {
      if (!WaitStep(not_full_, lock, deadline, abort, &producers_waiting_)) return false;
    }
    slots_[(head_ + size_) % slots_.size()] = item;
    ++size_;
    const bool wake = consumers_waiting_ != 0;
    lock.unlock();
    if (wake) not_empty_.notify_one();
    return true;
  }
  bool Pop(T& item, Clock::time_point deadline, const std::atomic<bool>& abort) {
    std::unique_lock<std::mutex> lock(mutex_);
    while (size_ == 0) {
      if (!WaitStep(not_empty_, lock, deadline, abort, &consumers_waiting_)) return false;
    }
    item = slots_[head_];
    head_ = (head_ + 1) % slots_.size();
    --size_;
    const bool wake = producers_waiting_ != 0;
    lock.unlock();
    if (wake) not_full_.notify_one();
    return true;
  }
  /// One lock acquisition for the whole batch, unless it does not fit: then the part
  /// that fits goes in, the consumer is woken if asleep, and the wait for room releases
  /// the lock as usual.
  bool PushBatch(const T* items, std::size_t count, Clock::time_point deadline,
                 const std::atomic<bool>& abort) {
    std::unique_lock<std::mutex> lock(mutex_);
    std::size_t done = 0;
    for (;;) {
      const std::size_t room = slots_.size() - size_;
      const std::size_t n = std::min(room, count - done);
      for (std::size_t i = 0; i < n; ++i) {
        slots_[(head_ + size_ + i) % slots_.size()] = items[done + i];
      }
      size_ += n;
      done += n;
      if (done == count) break;
      if (n != 0 && consumers_waiting_ != 0) not_empty_.notify_one();
      while (size_ == slots_.size()) {
        if (!WaitStep(not_full_, lock, deadline, abort, &producers_waiting_)) return false;
      }
    }
    const bool wake = consumers_waiting_ != 0;
    lock.unlock();
    if (wake) not_empty_.notify_one();
    return true;
  }
  /// Takes everything there is, up to `max`, under one lock acquisition.
  std::size_t PopBatch(T* out, std::size_t max, Clock::time_point deadline,
                       const std::atomic<bool>& abort) {
    std::unique_lock<std::mutex> lock(mutex_);
    while (size_ == 0) {
      if (!WaitStep(not_empty_, lock, deadline, abort, &consumers_waiting_)) return 0;
    }
    const std::size_t n = std::min(size_, max);
    for (std::size_t i = 0; i < n; ++i) {
      out[i] = slots_[(head_ + i) % slots_.size()];
    }
    head_ = (head_ + n) % slots_.size();
    size_ -= n;
    const bool wake = producers_waiting_ != 0;
    lock.unlock();
    if (wake) not_full_.notify_one();
    return n;
  }
  void Wake() {
    { std::lock_guard<std::mutex> lock(mutex_); }
    not_empty_.notify_all();
    not_full_.notify_all();
  }

 private:
  // One bounded sleep; false when the caller must give up.
  static bool WaitStep(std::condition_variable& cv, std::unique_lock<std::mutex>& lock,
                       Clock::time_point deadline, const std::atomic<bool>& abort, int* waiting) {
    if (abort.load(std::memory_order_relaxed) || Clock::now() > deadline) return false;
    ++*waiting;
    // Short slices so that `abort` is noticed even without Wake().
    cv.wait_for(lock, std::chrono::milliseconds(10));
    --*waiting;
    return true;
  }

  std::mutex mutex_;
  std::condition_variable not_empty_;
  std::condition_variable not_full_;
  std::vector<T> slots_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
  int producers_waiting_ = 0;
  int consumers_waiting_ = 0;
};

// ---- throughput ----------------------------------------------------------------------

/// What the benchmark thread and its partner thread share, away from either's stack.
struct alignas(kIndexBlockBytes) SharedState {
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> consumed{0};  // published once per iteration's worth
  std::atomic<std::uint64_t> out_of_order{0};
  std::atomic<std::uint64_t> checksum{0};
};

template <class Item>
Item MakeItem() {
  Item item{};
  if constexpr (sizeof(Item) > sizeof(std::uint64_t)) {
    for (std::size_t i = 0; i < item.payload.size(); ++i) {
      item.payload[i] = static_cast<std::byte>(i * 31 + 7);
    }
  }
  return item;
}

/// The benchmark thread produces `items_per_iteration` items per iteration into the
/// queue; a consumer thread (started once per run) pops and checks the sequence. An
/// iteration ends when the consumer has taken its last item. With kBatch > 1 the
/// producer pushes kBatch items per call and the consumer pops up to kBatch per call.
template <template <class> class Queue, class Item, std::size_t kBatch = 1>
void BM_Throughput(benchmark::State& state, std::int64_t items_per_iteration) {
  static_assert(kBatch >= 1);
  const ScopedBenchThreadPin pin;  // outlives the consumer thread
  auto queue = std::make_unique<Queue<Item>>();
  const auto per_iteration = static_cast<std::uint64_t>(items_per_iteration);
  // The consumer touches nothing on this thread's stack (the producer writes its item
  // there for every push): it gets copies and a block of its own.
  auto shared = std::make_unique<SharedState>();
  std::thread consumer([queue = queue.get(), shared = shared.get(), per_iteration] {
    PinPartnerThread();
    std::atomic<bool>& stop = shared->stop;
    std::atomic<std::uint64_t>& consumed = shared->consumed;
    std::atomic<std::uint64_t>& out_of_order = shared->out_of_order;
    std::atomic<std::uint64_t>& checksum = shared->checksum;
    std::uint64_t count = 0;
    std::uint64_t bad = 0;
    std::uint64_t sum = 0;
    std::uint64_t until_publish = per_iteration;
    const Clock::time_point never = Clock::time_point::max();
    auto take = [&](const Item& taken) {
      if (taken.seq != count) ++bad;
      if constexpr (sizeof(Item) > sizeof(std::uint64_t)) {
        sum += static_cast<std::uint64_t>(taken.payload[count & 511]);
      }
      ++count;
      if (--until_publish == 0) {
        consumed.store(count, std::memory_order_release);
        until_publish = per_iteration;
      }
    };
    if constexpr (kBatch == 1) {
      Item item{};
      while (queue->Pop(item, never, stop)) take(item);
    } else {
      // Off the stack: 32 KiB with 1 KiB items.
      auto batch = std::make_unique<std::array<Item, kBatch>>();
      for (;;) {
        const std::size_t n = queue->PopBatch(batch->data(), kBatch, never, stop);
        if (n == 0) break;
        for (std::size_t i = 0; i < n; ++i) take((*batch)[i]);
      }
    }
    out_of_order.store(bad, std::memory_order_relaxed);
    checksum.store(sum, std::memory_order_relaxed);
  });
  std::atomic<bool>& stop = shared->stop;
  std::atomic<std::uint64_t>& consumed = shared->consumed;

  Item item = MakeItem<Item>();
  std::unique_ptr<std::array<Item, kBatch>> batch;
  if constexpr (kBatch > 1) {
    batch = std::make_unique<std::array<Item, kBatch>>();
    batch->fill(item);
  }
  std::uint64_t seq = 0;
  bool failed = false;
  for (auto _ : state) {
    const Clock::time_point deadline = Clock::now() + kWaitDeadline;
    if constexpr (kBatch == 1) {
      for (std::uint64_t i = 0; i < per_iteration; ++i) {
        item.seq = seq++;
        if (!queue->Push(item, deadline, stop)) {
          failed = true;
          break;
        }
      }
    } else {
      for (std::uint64_t i = 0; i < per_iteration; i += kBatch) {
        for (Item& element : *batch) element.seq = seq++;
        if (!queue->PushBatch(batch->data(), kBatch, deadline, stop)) {
          failed = true;
          break;
        }
      }
    }
    Spinner spinner(deadline, stop);
    while (!failed && consumed.load(std::memory_order_acquire) < seq) {
      if (!spinner.Spin()) failed = true;
    }
    if (failed) {
      state.SkipWithError("timed out waiting for the queue (broken queue?)");
      break;
    }
  }
  stop.store(true, std::memory_order_release);
  queue->Wake();
  consumer.join();
  const std::uint64_t sum = shared->checksum.load();
  benchmark::DoNotOptimize(sum);

  if (!failed && shared->out_of_order.load() != 0) {
    state.SkipWithError("items arrived out of order");
  }
  state.SetItemsProcessed(state.iterations() * items_per_iteration);
  state.SetBytesProcessed(state.iterations() * items_per_iteration *
                          static_cast<std::int64_t>(sizeof(Item)));
}

// ---- round-trip latency --------------------------------------------------------------

/// Ping-pong: the benchmark thread sends a sequence number through one queue, an echo
/// thread sends it back through another. One steady_clock read per round trip.
template <template <class> class Queue>
void BM_RoundTrip(benchmark::State& state) {
  const ScopedBenchThreadPin pin;  // outlives the echo thread
  auto to_echo = std::make_unique<Queue<Item8>>();
  auto from_echo = std::make_unique<Queue<Item8>>();
  auto shared = std::make_unique<SharedState>();
  std::thread echo([to_echo = to_echo.get(), from_echo = from_echo.get(), &stop = shared->stop] {
    PinPartnerThread();
    Item8 item;
    const Clock::time_point never = Clock::time_point::max();
    while (to_echo->Pop(item, never, stop)) {
      if (!from_echo->Push(item, never, stop)) break;
    }
  });

  std::atomic<bool>& stop = shared->stop;
  std::vector<std::int64_t> samples(kMaxLatencySamples);  // preallocated
  std::size_t sample_count = 0;
  std::int64_t total_round_trips = 0;
  std::int64_t total_ns = 0;
  std::uint64_t seq = 0;
  bool failed = false;
  bool mismatch = false;
  for (auto _ : state) {
    const Clock::time_point deadline = Clock::now() + kWaitDeadline;
    Clock::time_point previous = Clock::now();
    for (int r = 0; r < kRoundTripsPerIteration; ++r) {
      Item8 ping{seq};
      Item8 pong;
      if (!to_echo->Push(ping, deadline, stop) || !from_echo->Pop(pong, deadline, stop)) {
        failed = true;
        break;
      }
      const Clock::time_point now = Clock::now();
      const std::int64_t ns =
          std::chrono::duration_cast<std::chrono::nanoseconds>(now - previous).count();
      previous = now;
      if (pong.seq != seq) mismatch = true;
      ++seq;
      total_ns += ns;
      ++total_round_trips;
      if (sample_count < samples.size()) samples[sample_count++] = ns;
    }
    if (failed) {
      state.SkipWithError("timed out waiting for the echo (broken queue?)");
      break;
    }
  }
  stop.store(true, std::memory_order_release);
  to_echo->Wake();
  from_echo->Wake();
  echo.join();

  if (!failed && mismatch) state.SkipWithError("echo returned the wrong sequence number");
  state.SetItemsProcessed(total_round_trips);
  if (sample_count != 0) {
    const auto end = samples.begin() + static_cast<std::ptrdiff_t>(sample_count);
    auto percentile = [&](double p) {
      const auto k = static_cast<std::ptrdiff_t>(p * static_cast<double>(sample_count - 1));
      std::nth_element(samples.begin(), samples.begin() + k, end);
      return static_cast<double>(samples[static_cast<std::size_t>(k)]);
    };
    state.counters["rt_ns"] =
        static_cast<double>(total_ns) / static_cast<double>(total_round_trips);
    state.counters["p50_ns"] = percentile(0.50);
    state.counters["p99_ns"] = percentile(0.99);
  }
}

// ---- reporting -----------------------------------------------------------------------

/// Console output as usual, plus a copy of every run for the ratio table. With
/// --benchmark_repetitions the table uses the median, otherwise the single run.
class CapturingReporter : public benchmark::ConsoleReporter {
 public:
  explicit CapturingReporter(OutputOptions options) : ConsoleReporter(options) {}

  void ReportRuns(const std::vector<Run>& reports) override {
    for (const Run& run : reports) {
      const std::string& name = run.run_name.function_name;
      if (run.run_type == Run::RT_Iteration) {
        runs_[name] = run;
      } else if (run.aggregate_name == "median") {
        medians_[name] = run;
      }
    }
    ConsoleReporter::ReportRuns(reports);
  }

  /// The named counter of the named benchmark; 0 when missing or failed.
  double Counter(const std::string& name, const std::string& counter) const {
    const Run* run = nullptr;
    if (const auto median = medians_.find(name); median != medians_.end()) {
      run = &median->second;
    } else if (const auto single = runs_.find(name); single != runs_.end()) {
      run = &single->second;
    }
    if (run == nullptr || run->error_occurred) return 0.0;
    const auto value = run->counters.find(counter);
    return value == run->counters.end() ? 0.0 : static_cast<double>(value->second);
  }

 private:
  std::map<std::string, Run> runs_;
  std::map<std::string, Run> medians_;
};

/// Colour only on a terminal and unless --benchmark_color=false (the library applies
/// that flag to its own default reporter only).
benchmark::ConsoleReporter::OutputOptions ConsoleOptions(int argc, char** argv) {
  bool color = isatty(fileno(stdout)) != 0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--benchmark_color=false" || arg == "--benchmark_color=no") color = false;
  }
  return color ? benchmark::ConsoleReporter::OO_ColorTabular
               : benchmark::ConsoleReporter::OO_Tabular;
}

std::string ThroughputName(const char* size, const char* queue) {
  return std::string("Throughput/") + size + "/" + queue;
}
std::string ThroughputBatchName(const char* size, const char* queue) {
  return std::string("ThroughputBatch/") + size + "/" + queue;
}
std::string RoundTripName(const char* queue) { return std::string("RoundTrip/") + queue; }

template <template <class> class Queue, class Item>
void RegisterThroughput(const char* size, std::int64_t items_per_iteration) {
  benchmark::RegisterBenchmark(ThroughputName(size, Queue<Item>::kName).c_str(),
                               &BM_Throughput<Queue, Item>, items_per_iteration)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
}

template <template <class> class Queue, class Item>
void RegisterThroughputBatch(const char* size, std::int64_t items_per_iteration) {
  benchmark::RegisterBenchmark(ThroughputBatchName(size, Queue<Item>::kName).c_str(),
                               &BM_Throughput<Queue, Item, kBatchSize>, items_per_iteration)
      ->UseRealTime()
      ->Unit(benchmark::kMillisecond);
}

template <template <class> class Queue>
void RegisterRoundTrip() {
  benchmark::RegisterBenchmark(RoundTripName(Queue<Item8>::kName).c_str(), &BM_RoundTrip<Queue>)
      ->UseRealTime()
      ->Unit(benchmark::kMicrosecond);
}

/// Registered by metric, so that the peers of each measurement print side by side.
void RegisterAll() {
  RegisterThroughput<VtpQueue, Item8>("8B", kItems8PerIteration);
  RegisterThroughput<BoostQueue, Item8>("8B", kItems8PerIteration);
  RegisterThroughput<MutexQueue, Item8>("8B", kItems8PerIteration);
  RegisterThroughput<VtpQueue, Item1KiB>("1KiB", kItems1KiBPerIteration);
  RegisterThroughput<BoostQueue, Item1KiB>("1KiB", kItems1KiBPerIteration);
  RegisterThroughput<MutexQueue, Item1KiB>("1KiB", kItems1KiBPerIteration);
  RegisterThroughputBatch<VtpQueue, Item8>("8B", kItems8PerIteration);
  RegisterThroughputBatch<BoostQueue, Item8>("8B", kItems8PerIteration);
  RegisterThroughputBatch<MutexQueue, Item8>("8B", kItems8PerIteration);
  RegisterThroughputBatch<VtpQueue, Item1KiB>("1KiB", kItems1KiBPerIteration);
  RegisterThroughputBatch<BoostQueue, Item1KiB>("1KiB", kItems1KiBPerIteration);
  RegisterThroughputBatch<MutexQueue, Item1KiB>("1KiB", kItems1KiBPerIteration);
  RegisterRoundTrip<VtpQueue>();
  RegisterRoundTrip<BoostQueue>();
  RegisterRoundTrip<MutexQueue>();
}

double Ratio(double numerator, double denominator) {
  return denominator > 0.0 ? numerator / denominator : 0.0;
}

/// One line of the pinning state for the table header.
std::string PinningSummary() {
  const PinningPlan& plan = Plan();
  if (!plan.enabled) {
    return "threads not pinned (" + std::to_string(plan.usable_cpus) + " usable CPU" +
           (plan.usable_cpus == 1 ? "" : "s") + ")";
  }
  const int failures = g_pin_failures.load();
  std::string text = "threads pinned: benchmark thread on CPU " + std::to_string(plan.bench_cpu) +
                     ", consumer/echo thread on CPU " + std::to_string(plan.partner_cpu);
  if (failures != 0) {
    text += " (WARNING: " + std::to_string(failures) +
            " pinning call(s) failed; those runs were not pinned)";
  }
  return text;
}

void PrintRatioTable(const CapturingReporter& reporter) {
  const char* kPeers[] = {"boost", "mutex"};
  struct ThroughputMetric {
    std::string (*name)(const char* size, const char* queue);
    const char* label;
  };
  const ThroughputMetric kThroughput[] = {{&ThroughputName, "throughput "},
                                          {&ThroughputBatchName, "batch32 "}};
  std::printf("\nvtp::SpscRing vs peers (capacity %zu, batch %zu; > 1 means vtp is better)\n",
              kQueueCapacity, kBatchSize);
  std::printf("%s\n", PinningSummary().c_str());
  std::printf("%-28s %12s %12s\n", "metric", "vtp/boost", "vtp/mutex");
  for (const ThroughputMetric& metric : kThroughput) {
    for (const char* size : {"8B", "1KiB"}) {
      const double vtp = reporter.Counter(metric.name(size, "vtp"), "items_per_second");
      std::printf("%-28s", (std::string(metric.label) + size + " (items/s)").c_str());
      for (const char* peer : kPeers) {
        std::printf(" %12.2f",
                    Ratio(vtp, reporter.Counter(metric.name(size, peer), "items_per_second")));
      }
      std::printf("\n");
    }
  }
  for (const char* counter : {"rt_ns", "p50_ns", "p99_ns"}) {
    // Latency: peer time over vtp time, so that > 1 still means vtp is better.
    const double vtp = reporter.Counter(RoundTripName("vtp"), counter);
    std::printf("%-28s", (std::string("round trip ") + counter + " (peer/vtp)").c_str());
    for (const char* peer : kPeers) {
      std::printf(" %12.2f", Ratio(reporter.Counter(RoundTripName(peer), counter), vtp));
    }
    std::printf("\n");
  }
  double lowest = 0;
  bool first = true;
  for (const ThroughputMetric& metric : kThroughput) {
    for (const char* size : {"8B", "1KiB"}) {
      const double r = Ratio(reporter.Counter(metric.name(size, "vtp"), "items_per_second"),
                             reporter.Counter(metric.name(size, "boost"), "items_per_second"));
      lowest = first ? r : std::min(lowest, r);
      first = false;
    }
  }
  // "8-byte items" as the issue measured them (1.81x): item by item. Batches of 32 move
  // four cache lines per batch either way, which bounds both queues alike (their row is
  // under the first goal).
  const double items_8b =
      Ratio(reporter.Counter(ThroughputName("8B", "vtp"), "items_per_second"),
            reporter.Counter(ThroughputName("8B", "boost"), "items_per_second"));
  std::printf("goal no throughput row below 1.0x boost: lowest %.2f -> %s\n", lowest,
              lowest >= 1.0 ? "met" : "NOT met");
  std::printf("goal 8-byte items (item by item) >= 1.5x boost: %.2f -> %s\n", items_8b,
              items_8b >= 1.5 ? "met" : "NOT met");
  std::printf("\n%-28s %12s %12s %12s\n", "absolute", "vtp", "boost", "mutex");
  for (const ThroughputMetric& metric : kThroughput) {
    for (const char* size : {"8B", "1KiB"}) {
      std::printf("%-28s", (std::string(metric.label) + size + " (Mitems/s)").c_str());
      for (const char* queue : {"vtp", "boost", "mutex"}) {
        std::printf(" %12.2f",
                    reporter.Counter(metric.name(size, queue), "items_per_second") / 1e6);
      }
      std::printf("\n");
    }
  }
  for (const char* counter : {"rt_ns", "p50_ns", "p99_ns"}) {
    std::printf("%-28s", (std::string("round trip ") + counter).c_str());
    for (const char* queue : {"vtp", "boost", "mutex"}) {
      std::printf(" %12.0f", reporter.Counter(RoundTripName(queue), counter));
    }
    std::printf("\n");
  }
  std::printf("(0.00 marks a benchmark that was filtered out or failed)\n");
}

/// Spinning benchmarks need both sides on a core: on a busy machine the lock-free
/// numbers collapse (a waiter spins while its partner is descheduled). Say so up front.
void WarnIfBusy() {
  double load[1] = {0.0};
  const unsigned cpus = std::thread::hardware_concurrency();
  if (getloadavg(load, 1) == 1 && cpus != 0 && load[0] > 0.5 * cpus) {
    std::fprintf(stderr,
                 "warning: 1-minute load average %.2f on %u CPUs; the two benchmark threads "
                 "will compete for cores and the spinning queues will look much slower\n",
                 load[0], cpus);
  }
}

constexpr int kDefaultRepetitions = 7;

/// argv (null-terminated) with interleaved repetitions added unless the caller set
/// --benchmark_repetitions; the table then reads the medians.
std::vector<char*> WithDefaultRepetitions(int argc, char** argv) {
  static std::string repetitions = "--benchmark_repetitions=" + std::to_string(kDefaultRepetitions);
  static std::string interleaving = "--benchmark_enable_random_interleaving=true";
  static std::string aggregates = "--benchmark_display_aggregates_only=true";
  std::vector<char*> args(argv, argv + argc);
  const bool set = std::any_of(args.begin(), args.end(), [](const char* a) {
    return std::string_view(a).starts_with("--benchmark_repetitions");
  });
  if (!set) {
    for (std::string* flag : {&repetitions, &interleaving, &aggregates})
      args.push_back(flag->data());
  }
  args.push_back(nullptr);
  return args;
}

}  // namespace
}  // namespace vtp

int main(int argc, char** argv) {
  vtp::RegisterAll();
  std::vector<char*> args = vtp::WithDefaultRepetitions(argc, argv);
  argc = static_cast<int>(args.size()) - 1;
  argv = args.data();
  // Before Initialize, which removes the flags it recognizes from argv.
  vtp::CapturingReporter reporter(vtp::ConsoleOptions(argc, argv));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  vtp::WarnIfBusy();
  vtp::InitPinningPlan();
  benchmark::RunSpecifiedBenchmarks(&reporter);
  vtp::PrintRatioTable(reporter);
  benchmark::Shutdown();
  return 0;
}
