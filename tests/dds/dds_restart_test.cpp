// A publisher killed (SIGKILL) and restarted, with real Fast DDS participants in real
// processes (fault_publisher): the three kinds of subscriber — the DdsSubscribe stage,
// `vtpipe echo` and the Subscriber<M> API — keep running and get the new publisher's
// samples without a restart; and a `state` topic (reliable, transient local) hands a
// late joiner the restarted publisher's last value.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "dds/subscriber.h"
#include "tests/dds/dds_stage_rigs.h"
#include "tests/dds/shm_leftovers.h"
#include "tests/testing/child_process.h"
#include "tests/testing/temp_path.h"
#include "vtp/tactile.pb.h"

#ifndef VTPIPE_BINARY
#error "VTPIPE_BINARY must name the vtpipe executable"
#endif
#ifndef FAULT_PUBLISHER_BINARY
#error "FAULT_PUBLISHER_BINARY must name the fault_publisher executable"
#endif

namespace vtp::io {
namespace {

using dds::testing::TestDomain;
using dds::testing::UniqueTopic;
using dds::testing::WaitUntil;
using ::testing::ElementsAre;
using testing::SubscribeParams;
using testing::SubscribeRig;

constexpr std::int64_t kFirstRun = 1'000'000;   // origins of the first publisher
constexpr std::int64_t kSecondRun = 2'000'000;  // and of the restarted one

/// A fault_publisher process; SIGKILLed when it goes out of scope if still running.
class Publisher {
 public:
  Publisher(const std::string& topic, const std::string& qos, std::int64_t first, int count)
      : out_(vtp::testing::TempPath("publisher_" + std::to_string(first) + ".out")) {
    vtp::testing::ChildOptions options;
    options.stdout_path = out_;
    options.stderr_path = out_ + ".err";
    pid_ =
        vtp::testing::SpawnChild({FAULT_PUBLISHER_BINARY, topic, std::to_string(TestDomain()), qos,
                                  "4", "both", std::to_string(first), std::to_string(count), "2"},
                                 options);
  }
  ~Publisher() { Kill(); }
  void Kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    vtp::testing::WaitForChild(pid_);
    pid_ = -1;
  }
  /// A publisher with a count has written them all.
  bool Finished() const {
    return vtp::testing::SlurpFile(out_).find("published") != std::string::npos;
  }

 private:
  std::string out_;
  pid_t pid_ = -1;
};

/// `vtpipe echo TOPIC` in a process of its own; its printed origins.
class Echo {
 public:
  Echo(const std::string& topic, const std::vector<std::string>& extra)
      : out_(vtp::testing::TempPath("echo_" + std::to_string(++made_) + ".out")) {
    std::vector<std::string> argv = {VTPIPE_BINARY,
                                     "echo",
                                     topic,
                                     "--type",
                                     "ContactSet",
                                     "--domain",
                                     std::to_string(TestDomain())};
    argv.insert(argv.end(), extra.begin(), extra.end());
    vtp::testing::ChildOptions options;
    options.stdout_path = out_;
    options.stderr_path = out_ + ".err";
    pid_ = vtp::testing::SpawnChild(argv, options);
  }
  ~Echo() { Stop(); }
  /// Ctrl-C; the exit code.
  int Stop() {
    if (pid_ <= 0) return exit_code_;
    ::kill(pid_, SIGINT);
    exit_code_ = vtp::testing::WaitForChild(pid_);
    pid_ = -1;
    return exit_code_;
  }
  /// Exit code once it ends by itself (--count).
  int Wait() {
    if (pid_ > 0) exit_code_ = vtp::testing::WaitForChild(pid_);
    pid_ = -1;
    return exit_code_;
  }
  std::vector<std::int64_t> Origins() const {
    // Each "origin_ns: DIGITS" in echo's output (no std::regex: GCC 12 warns
    // maybe-uninitialized inside <regex> in the ASan build, which -Werror makes fatal).
    const std::string text = vtp::testing::SlurpFile(out_);
    const std::string key = "origin_ns: ";
    std::vector<std::int64_t> out;
    for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at)) {
      at += key.size();
      std::size_t end = at;
      while (end < text.size() && text[end] >= '0' && text[end] <= '9') ++end;
      if (end > at) out.push_back(std::stoll(text.substr(at, end - at)));
    }
    return out;
  }
  std::string Errors() const { return vtp::testing::SlurpFile(out_ + ".err"); }

 private:
  static inline int made_ = 0;
  std::string out_;
  pid_t pid_ = -1;
  int exit_code_ = -1;
};

/// Subscriber<M> collecting origins.
struct ApiSubscriber {
  ApiSubscriber(const std::string& topic, const std::string& qos)
      : subscriber(topic,
                   [this](const v1::ContactSet& set, const dds::SampleMeta&) {
                     std::lock_guard lock(mutex);
                     origins.push_back(set.header().origin_ns());
                   },
                   {.domain_id = TestDomain(), .qos = qos}) {}
  std::vector<std::int64_t> Origins() {
    std::lock_guard lock(mutex);
    return origins;
  }
  std::mutex mutex;
  std::vector<std::int64_t> origins;
  dds::Subscriber<v1::ContactSet> subscriber;
};

std::vector<std::int64_t> RigOrigins(SubscribeRig& rig) {
  rig.Poll();
  std::vector<std::int64_t> out;
  for (const WireEnvelope& e : rig.collector.envelopes()) out.push_back(e.origin_ns);
  return out;
}

bool AnyFrom(const std::vector<std::int64_t>& origins, std::int64_t run) {
  return std::any_of(origins.begin(), origins.end(),
                     [run](std::int64_t o) { return o >= run && o < run + 1'000'000; });
}

/// The origins of one run are increasing: nothing repeated or reordered.
bool IncreasingWithin(const std::vector<std::int64_t>& origins, std::int64_t run) {
  std::int64_t last = -1;
  for (std::int64_t o : origins) {
    if (o < run || o >= run + 1'000'000) continue;
    if (o <= last) return false;
    last = o;
  }
  return true;
}

std::vector<std::int64_t> From(const std::vector<std::int64_t>& origins, std::int64_t run) {
  std::vector<std::int64_t> out;
  for (std::int64_t o : origins) {
    if (o >= run && o < run + 1'000'000) out.push_back(o);
  }
  return out;
}

/// Removes the shared memory the killed publishers leave behind (shm_leftovers.h).
class DdsRestart : public ::testing::Test {
 protected:
  void TearDown() override { dds::testing::RemoveShmLeftovers(before_, TestDomain()); }

 private:
  std::set<std::string> before_ = dds::testing::ShmEntries();
};

TEST_F(DdsRestart, SubscribersResumeWhenTheirPublisherIsKilledAndRestarted) {
  const std::string topic = UniqueTopic("restart");
  SubscribeRig rig(*FindWireType("ContactSet"),
                   SubscribeParams("ContactSet", topic, "both", "sensor", 16));
  rig.subscribe.Start();
  ApiSubscriber api(topic, "sensor");
  Echo echo(topic, {});

  auto first = std::make_unique<Publisher>(topic, "sensor", kFirstRun, 0);
  ASSERT_TRUE(WaitUntil([&] {
    return AnyFrom(RigOrigins(rig), kFirstRun) && AnyFrom(api.Origins(), kFirstRun) &&
           AnyFrom(echo.Origins(), kFirstRun);
  })) << "the first publisher never reached every subscriber";
  first->Kill();  // SIGKILL: no goodbye, its participant just stops

  Publisher second(topic, "sensor", kSecondRun, 0);
  EXPECT_TRUE(WaitUntil([&] { return AnyFrom(RigOrigins(rig), kSecondRun); }))
      << "DdsSubscribe did not resume";
  EXPECT_TRUE(WaitUntil([&] { return AnyFrom(api.Origins(), kSecondRun); }))
      << "Subscriber<M> did not resume";
  EXPECT_TRUE(WaitUntil([&] { return AnyFrom(echo.Origins(), kSecondRun); }))
      << "vtpipe echo did not resume";
  second.Kill();

  for (const auto& origins : {RigOrigins(rig), api.Origins(), echo.Origins()}) {
    EXPECT_TRUE(IncreasingWithin(origins, kFirstRun));
    EXPECT_TRUE(IncreasingWithin(origins, kSecondRun));
  }
  EXPECT_EQ(rig.subscribe.metrics().bad_inputs.Get(), 0u);
  EXPECT_EQ(api.subscriber.undecodable(), 0u);
  EXPECT_EQ(echo.Stop(), 0) << echo.Errors();
}

TEST_F(DdsRestart, AStateTopicHandsALateJoinerTheRestartedPublishersLastValue) {
  const std::string topic = UniqueTopic("state_restart");
  SubscribeRig live(*FindWireType("ContactSet"),
                    SubscribeParams("ContactSet", topic, "both", "state", 64));
  live.subscribe.Start();
  auto first = std::make_unique<Publisher>(topic, "state", kFirstRun, 0);
  ASSERT_TRUE(WaitUntil([&] { return AnyFrom(RigOrigins(live), kFirstRun); }));
  first->Kill();

  // The restarted publisher writes 10 values and goes quiet, alive; depth 4 keeps the last 4.
  Publisher second(topic, "state", kSecondRun, 10);
  ASSERT_TRUE(WaitUntil([&] { return second.Finished(); }));
  // The live reliable subscriber resumes: what the new writer still had when they
  // matched (its last 4 at least) and everything after, in order, up to the last value.
  ASSERT_TRUE(WaitUntil([&] {
    const std::vector<std::int64_t> got = From(RigOrigins(live), kSecondRun);
    return !got.empty() && got.back() == kSecondRun + 9;
  })) << ::testing::PrintToString(From(RigOrigins(live), kSecondRun));
  const std::vector<std::int64_t> resumed = From(RigOrigins(live), kSecondRun);
  EXPECT_GE(resumed.size(), 4u);
  EXPECT_TRUE(IncreasingWithin(resumed, kSecondRun));
  for (std::size_t i = 1; i < resumed.size(); ++i) EXPECT_EQ(resumed[i], resumed[i - 1] + 1);

  // Late joiners of each kind, after the last write.
  const std::vector<std::int64_t> last_four = {kSecondRun + 6, kSecondRun + 7, kSecondRun + 8,
                                               kSecondRun + 9};
  SubscribeRig late(*FindWireType("ContactSet"),
                    SubscribeParams("ContactSet", topic, "both", "state", 16));
  late.subscribe.Start();
  ApiSubscriber api(topic, "state");
  Echo echo(topic, {"--qos", "state", "--count", "4"});
  ASSERT_TRUE(WaitUntil([&] { return RigOrigins(late).size() >= 4; }));
  ASSERT_TRUE(WaitUntil([&] { return api.Origins().size() >= 4; }));
  EXPECT_EQ(echo.Wait(), 0) << echo.Errors();
  EXPECT_THAT(RigOrigins(late),
              ElementsAre(last_four[0], last_four[1], last_four[2], last_four[3]));
  EXPECT_THAT(api.Origins(), ElementsAre(last_four[0], last_four[1], last_four[2], last_four[3]));
  EXPECT_THAT(echo.Origins(), ElementsAre(last_four[0], last_four[1], last_four[2], last_four[3]));
}

}  // namespace
}  // namespace vtp::io
