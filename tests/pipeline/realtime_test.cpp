// Real-time groups (docs/runtime.md#real-time-groups): `priority` (SCHED_FIFO) and
// `lock_memory` (mlockall) as the graph gives them, the executor's refusal when the
// process may not have them (checked before any stage or thread starts), the thread's
// policy as a stage sees it from inside Process, and --no-rt. The refusals run in a
// forked child (a death test) that drops CAP_SYS_NICE and CAP_IPC_LOCK and lowers its
// limits, since CI runs the tests as root.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <linux/capability.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include "pipeline/catalog.h"
#include "pipeline/config_error.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "pipeline/realtime.h"
#include "tests/testing/test_stages.h"

namespace vtp {
namespace {

using testing::CounterSource;
using ::testing::HasSubstr;
using testing::Tick;

constexpr std::int64_t kHangNs = 20'000'000'000;

/// Locked memory of this process (VmLck, kB).
long LockedKb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmLck:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

/// A sink that records, from inside Process, the scheduling policy of its thread.
class SchedProbe final : public StageOf<SchedProbe> {
 public:
  using Params = NoParams;
  static constexpr std::string_view kKind = "SchedProbe";
  static constexpr std::string_view kDoc = "records its thread's policy and priority";
  explicit SchedProbe(const Params&) {}
  void Start() override { started.store(true); }
  void Process() override {
    Message<Tick> m;
    if (!in.Read(m)) return;
    sched_param param{};
    policy = sched_getscheduler(0);
    sched_getparam(0, &param);
    priority = param.sched_priority;
    locked_kb = LockedKb();
    ++seen;
  }
  InputPort<Tick> in{*this, "in"};
  int policy = -1;
  int priority = -1;
  long locked_kb = -1;
  int seen = 0;
  static inline std::atomic<bool> started{false};
};

const Catalog& Kinds() {
  static const Catalog catalog = [] {
    Catalog c;
    c.Add<CounterSource>();
    c.Add<SchedProbe>();
    return c;
  }();
  return catalog;
}

/// sensors: the probe at `sensors_body`; main: the source and a second probe.
std::string RtGraph(const std::string& sensors_body, const std::string& clock = "realtime") {
  return "name: rt\nclock: " + clock + "\ngroups:\n  sensors: " + sensors_body +
         "\nstages:\n"
         "  src: {kind: CounterSource, params: {rate_hz: 1000, count: 20}}\n"
         "  probe: {kind: SchedProbe, group: sensors}\n"
         "  plain: {kind: SchedProbe}\n"
         "connections:\n"
         "  - {from: src.out, to: probe.in}\n"
         "  - {from: src.out, to: plain.in}\n";
}

std::unique_ptr<Graph> Load(const std::string& yaml) {
  try {
    return Graph::FromText(yaml, "test.yaml", Kinds());
  } catch (const GraphError& e) {
    ADD_FAILURE() << "graph does not load:\n" << e.what() << "\n--- graph:\n" << yaml;
    return nullptr;
  }
}

SchedProbe& Probe(const Graph& graph, std::string_view name) {
  return dynamic_cast<SchedProbe&>(*graph.FindStage(name));
}

bool RunToEnd(Executor& executor) {
  executor.Start();
  if (!executor.WaitFor(kHangNs)) {
    ADD_FAILURE() << "the run did not end";
    executor.RequestStop();
    return false;
  }
  executor.Join();
  return true;
}

/// In a death test's child: no CAP_SYS_NICE, no CAP_IPC_LOCK, RLIMIT_RTPRIO 0,
/// RLIMIT_MEMLOCK 64 KiB: what an unprivileged user without limits.conf entries has.
void BecomeUnprivileged() {
  __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[2] = {};
  if (syscall(SYS_capget, &header, data) != 0) _exit(10);
  for (int cap : {CAP_SYS_NICE, CAP_IPC_LOCK}) {
    data[cap / 32].effective &= ~(1u << (cap % 32));
    data[cap / 32].permitted &= ~(1u << (cap % 32));
  }
  if (syscall(SYS_capset, &header, data) != 0) _exit(11);
  const rlimit rtprio{0, 0};
  const rlimit memlock{64 * 1024, 64 * 1024};
  if (setrlimit(RLIMIT_RTPRIO, &rtprio) != 0 || setrlimit(RLIMIT_MEMLOCK, &memlock) != 0) {
    _exit(12);
  }
}

/// The child: Start must refuse, before any stage starts; prints the message and exits 0.
void ExpectRefusalInChild(const std::string& sensors_body) {
  BecomeUnprivileged();
  std::unique_ptr<Graph> graph = Graph::FromText(RtGraph(sensors_body), "test.yaml", Kinds());
  Executor executor(*graph, RunOptions{});
  try {
    executor.Start();
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "refused: %s\n", e.what());
    _exit(SchedProbe::started.load() ? 3 : 0);
  }
  std::fprintf(stderr, "started although not permitted\n");
  _exit(4);
}

// AddressSanitizer intercepts mlock and mlockall as no-ops (it would otherwise lock its
// terabytes of shadow), so memory locking is checked only in the builds without it.
constexpr bool kMlockIsANoOp =
#if defined(__SANITIZE_ADDRESS__)
    true;
#else
    false;
#endif

TEST(RealtimeGroups, ParsesPriorityAndLockMemory) {
  std::unique_ptr<Graph> graph = Load(RtGraph("{priority: 80, lock_memory: true, wait: park}"));
  ASSERT_TRUE(graph);
  const GroupConfig* sensors = nullptr;
  const GroupConfig* main = nullptr;
  for (const StageGroup& g : graph->groups()) {
    if (g.config.name == "sensors") sensors = &g.config;
    if (g.config.name == "main") main = &g.config;
  }
  ASSERT_TRUE(sensors && main);
  EXPECT_EQ(sensors->priority, 80);
  EXPECT_TRUE(sensors->lock_memory);
  EXPECT_EQ(main->priority, 0);
  EXPECT_FALSE(main->lock_memory);
}

TEST(RealtimeGroupsDeathTest, PriorityNotPermittedIsAnErrorNamingTheGroup) {
  EXPECT_EXIT(ExpectRefusalInChild("{priority: 80, wait: park}"), ::testing::ExitedWithCode(0),
              "refused: group 'sensors': priority 80 needs CAP_SYS_NICE or an RLIMIT_RTPRIO of "
              "at least 80 \\(now 0\\); see docs/runtime.md or run with --no-rt");
}

TEST(RealtimeGroupsDeathTest, LockMemoryNotPermittedIsAnErrorNamingTheGroup) {
  if (kMlockIsANoOp) GTEST_SKIP() << "AddressSanitizer makes mlockall a no-op";
  EXPECT_EXIT(ExpectRefusalInChild("{lock_memory: true, wait: park}"), ::testing::ExitedWithCode(0),
              "refused: group 'sensors': lock_memory needs CAP_IPC_LOCK or an RLIMIT_MEMLOCK "
              "above the process's size \\(now 64 KiB; mlockall: .*\\); see docs/runtime.md");
}

void RunWithNoRtInChild() {
  BecomeUnprivileged();
  std::unique_ptr<Graph> graph = Graph::FromText(
      RtGraph("{priority: 80, lock_memory: true, wait: park}"), "test.yaml", Kinds());
  RunOptions options;
  options.no_rt = true;
  Executor executor(*graph, options);
  executor.Start();
  if (!executor.WaitFor(kHangNs)) _exit(5);
  executor.Join();
  const SchedProbe& probe = Probe(*graph, "probe");
  std::fprintf(stderr, "ran: seen %d policy %d note %s\n", probe.seen, probe.policy,
               executor.notes().empty() ? "-" : executor.notes()[0].c_str());
  _exit(probe.seen == 20 && probe.policy == SCHED_OTHER ? 0 : 6);
}

TEST(RealtimeGroupsDeathTest, NoRtRunsUnprivilegedAndIgnoresBoth) {
  EXPECT_EXIT(RunWithNoRtInChild(), ::testing::ExitedWithCode(0),
              "ran: seen 20 policy 0 note group 'sensors': --no-rt: priority and lock_memory "
              "ignored");
}

TEST(RealtimeGroups, GroupThreadRunsFifoAtItsPriorityWithMemoryLocked) {
  if (const std::string why = FifoRefusal(20); !why.empty()) GTEST_SKIP() << why;
  std::unique_ptr<Graph> graph = Load(RtGraph("{priority: 20, lock_memory: true, wait: park}"));
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{});
  ASSERT_TRUE(RunToEnd(executor));
  ASSERT_FALSE(executor.failure()) << executor.failure()->message;
  const SchedProbe& probe = Probe(*graph, "probe");
  EXPECT_EQ(probe.seen, 20);
  EXPECT_EQ(probe.policy, SCHED_FIFO);
  EXPECT_EQ(probe.priority, 20);
  if (!kMlockIsANoOp) {
    EXPECT_GT(probe.locked_kb, 0) << "mlockall did not lock the process's memory";
  }
  const SchedProbe& plain = Probe(*graph, "plain");  // group main asked for nothing
  EXPECT_EQ(plain.policy, SCHED_OTHER);
  EXPECT_EQ(LockedKb(), 0) << "Join gives the memory back (munlockall)";
  // The calling thread was only tried, and reverted.
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER);
}

TEST(RealtimeGroups, NoRtIgnoresBothWherePermitted) {
  std::unique_ptr<Graph> graph = Load(RtGraph("{priority: 20, lock_memory: true, wait: park}"));
  ASSERT_TRUE(graph);
  RunOptions options;
  options.no_rt = true;
  Executor executor(*graph, options);
  ASSERT_EQ(executor.notes().size(), 1u);
  EXPECT_THAT(executor.notes()[0], HasSubstr("--no-rt: priority and lock_memory ignored"));
  ASSERT_TRUE(RunToEnd(executor));
  const SchedProbe& probe = Probe(*graph, "probe");
  EXPECT_EQ(probe.seen, 20);
  EXPECT_EQ(probe.policy, SCHED_OTHER);
  EXPECT_EQ(probe.locked_kb, 0);
}

TEST(RealtimeGroups, LockstepClocksIgnoreBothWithANote) {
  std::unique_ptr<Graph> graph =
      Load(RtGraph("{priority: 20, lock_memory: true, wait: park}", "simulated"));
  ASSERT_TRUE(graph);
  Executor executor(*graph, RunOptions{});
  ASSERT_EQ(executor.notes().size(), 1u);
  EXPECT_THAT(executor.notes()[0], HasSubstr("ignored under clock simulated"));
  ASSERT_TRUE(RunToEnd(executor));
  EXPECT_EQ(Probe(*graph, "probe").policy, SCHED_OTHER);
}

}  // namespace
}  // namespace vtp
