#pragma once
/// @file
/// Drives one stage without threads or a graph: feed its inputs, call Process, read its
/// outputs, on a simulated clock the test sets.
///
///   TactileSim sim(params);
///   StageHarness h(sim);
///   h.SetTimeNs(0);
///   h.Process();
///   auto frames = h.Drain<TactileFrame>("frames");

#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/clock.h"
#include "pipeline/stage.h"

namespace vtp::testing {

class StageHarness {
 public:
  explicit StageHarness(Stage& stage, std::size_t capacity = 1024)
      : stage_(stage), capacity_(capacity) {
    if (stage_.name().empty()) stage_.set_name("under_test");
    stage_.set_clock(&clock_);
  }

  void SetTimeNs(std::int64_t now_ns) { clock_.Set(now_ns); }
  std::int64_t NowNs() const { return clock_.NowNs(); }

  /// Queues `payload` on input `port` (created on first use).
  template <Payload T>
  void Feed(std::string_view port, const T& payload, std::int64_t origin_ns = 0) {
    Feeder<T>& feeder = FeederFor<T>(port);
    feeder.out.Emit(payload, origin_ns);
  }

  /// Calls Start once, then Process.
  void Process() {
    if (!started_) {
      stage_.Start();
      started_ = true;
    }
    stage_.Process();
  }
  /// Calls Process while any queue input has a message.
  void ProcessAll() {
    do {
      Process();
    } while (AnyInputHasData());
  }

  /// Connects a collector to output `port`; call before Process for each output read.
  template <Payload T>
  void Watch(std::string_view port) {
    OutputPortBase* out = FindPort(stage_.outputs(), port);
    auto collector = std::make_unique<Collector<T>>();
    collector->set_name("collect_" + std::string(port));
    collector->set_clock(&clock_);
    edges_.push_back(ConnectPorts(*out, collector->in, capacity_, Overflow::kDropNewest));
    collectors_.emplace_back(std::string(port), std::move(collector));
  }

  /// Every message emitted on output `port` since the last Drain.
  template <Payload T>
  std::vector<Message<T>> Drain(std::string_view port) {
    Collector<T>& collector = CollectorFor<T>(port);
    std::vector<Message<T>> out;
    Message<T> m;
    while (collector.in.Read(m)) out.push_back(m);
    return out;
  }

 private:
  template <Payload T>
  struct Feeder final : Stage {
    std::string_view kind() const override { return "HarnessFeeder"; }
    void Process() override {}
    OutputPort<T> out{*this, "out"};
  };
  template <Payload T>
  struct Collector final : Stage {
    std::string_view kind() const override { return "HarnessCollector"; }
    void Process() override {}
    InputPort<T> in{*this, "in"};
  };

  template <class P>
  P* FindPort(const std::vector<P*>& ports, std::string_view name) {
    for (P* p : ports) {
      if (p->name() == name) return p;
    }
    throw std::invalid_argument("stage " + std::string(stage_.kind()) + " has no port '" +
                                std::string(name) + "'");
  }

  template <Payload T>
  Feeder<T>& FeederFor(std::string_view port) {
    InputPortBase* in = FindPort(stage_.inputs(), port);
    for (auto& [name, helper] : feeders_) {
      if (name == port) return static_cast<Feeder<T>&>(*helper);
    }
    auto feeder = std::make_unique<Feeder<T>>();
    feeder->set_name("feed_" + std::string(port));
    feeder->set_clock(&clock_);
    edges_.push_back(ConnectPorts(feeder->out, *in, capacity_, Overflow::kDropNewest));
    Feeder<T>& ref = *feeder;
    feeders_.emplace_back(std::string(port), std::move(feeder));
    return ref;
  }

  template <Payload T>
  Collector<T>& CollectorFor(std::string_view port) {
    for (auto& [name, helper] : collectors_) {
      if (name == port) return static_cast<Collector<T>&>(*helper);
    }
    throw std::invalid_argument("call Watch<T>(\"" + std::string(port) +
                                "\") before the stage runs");
  }

  bool AnyInputHasData() const {
    for (const InputPortBase* in : stage_.inputs()) {
      if (in->mode() == InputMode::kQueue && in->HasData()) return true;
    }
    return false;
  }

  Stage& stage_;
  std::size_t capacity_;
  SimulatedClock clock_;
  bool started_ = false;
  std::vector<std::pair<std::string, std::unique_ptr<Stage>>> feeders_;
  std::vector<std::pair<std::string, std::unique_ptr<Stage>>> collectors_;
  std::vector<std::unique_ptr<EdgeBase>> edges_;
};

}  // namespace vtp::testing
