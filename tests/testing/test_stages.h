#pragma once
/// @file
/// Small stages for runtime tests: a counting source, a pass-through, a collecting sink,
/// a stage that throws, and a fusion stage with a latest input. TestCatalog() lists them
/// next to the built-in kinds.

#include <cstdint>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "pipeline/catalog.h"
#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "pipeline/stage.h"

namespace vtp::testing {

struct Tick {
  static constexpr std::string_view kTypeName = "Tick";
  std::int64_t value = 0;
};

struct Other {
  static constexpr std::string_view kTypeName = "Other";
  double x = 0;
};

struct CounterSourceParams {
  double rate_hz = 1000;   // 0: free-run
  std::int64_t count = 0;  // ends after this many; 0: never
  std::int64_t start = 0;

  template <class V>
  void Visit(V& v) {
    v("rate_hz", rate_hz, "ticks per second; 0 free-runs").NonNegative();
    v("count", count, "end of stream after this many ticks; 0: never").NonNegative();
    v("start", start, "first value");
  }
};

/// Emits start, start+1, ... on `out`.
class CounterSource final : public StageOf<CounterSource> {
 public:
  using Params = CounterSourceParams;
  static constexpr std::string_view kKind = "CounterSource";
  static constexpr std::string_view kDoc = "emits consecutive integers";
  explicit CounterSource(const Params& p)
      : p_(p),
        period_ns_(p.rate_hz > 0 ? static_cast<std::int64_t>(1e9 / p.rate_hz) : 0),
        next_(p.start) {}
  std::int64_t period_ns() const override { return period_ns_; }
  void Process() override {
    out.Emit(Tick{next_++}, NowNs());
    if (p_.count > 0 && next_ - p_.start >= p_.count) Finish();
  }
  OutputPort<Tick> out{*this, "out"};

 private:
  Params p_;
  std::int64_t period_ns_;
  std::int64_t next_;
};

struct PassParams {
  std::int64_t add = 0;
  std::int64_t throw_at = -1;  // throw when this value arrives; -1: never
  template <class V>
  void Visit(V& v) {
    v("add", add, "added to each value");
    v("throw_at", throw_at, "throw std::runtime_error on this value; -1: never");
  }
};

/// Forwards each tick, adding `add`; throws on `throw_at`.
class Pass final : public StageOf<Pass> {
 public:
  using Params = PassParams;
  static constexpr std::string_view kKind = "Pass";
  static constexpr std::string_view kDoc = "forwards ticks";
  explicit Pass(const Params& p) : p_(p) {}
  void Process() override {
    if (!in.Read(message_)) return;
    if (message_.payload.value == p_.throw_at) {
      throw std::runtime_error("value " + std::to_string(p_.throw_at) + " is not allowed");
    }
    message_.payload.value += p_.add;
    out.Emit(message_.payload, message_.origin_ns);
  }
  InputPort<Tick> in{*this, "in"};
  OutputPort<Tick> out{*this, "out"};

 private:
  Params p_;
  Message<Tick> message_;
};

/// Keeps every value received (tests read them after the run).
class CollectSink final : public StageOf<CollectSink> {
 public:
  using Params = NoParams;
  static constexpr std::string_view kKind = "CollectSink";
  static constexpr std::string_view kDoc = "keeps every tick";
  explicit CollectSink(const Params&) {}
  void Start() override { values.reserve(1 << 16); }
  void Process() override {
    Message<Tick> m;
    if (in.Read(m)) values.push_back(m.payload.value);
  }
  InputPort<Tick> in{*this, "in"};
  std::vector<std::int64_t> values;
};

/// Triggered by `fast` (queue); samples `slow` (latest); emits fast + slow.
class SampleAndHold final : public StageOf<SampleAndHold> {
 public:
  using Params = NoParams;
  static constexpr std::string_view kKind = "SampleAndHold";
  static constexpr std::string_view kDoc = "adds the newest slow value to each fast one";
  explicit SampleAndHold(const Params&) {}
  void Process() override {
    if (!fast.Read(message_)) return;
    const Message<Tick>* held = slow.Latest();
    out.Emit(Tick{message_.payload.value + (held ? held->payload.value : 0)}, message_.origin_ns);
  }
  InputPort<Tick> fast{*this, "fast"};
  InputPort<Tick> slow{*this, "slow", InputMode::kLatest, /*optional=*/true};
  OutputPort<Tick> out{*this, "out"};

 private:
  Message<Tick> message_;
};

/// Takes `Other`: for port type mismatch tests.
class OtherSink final : public StageOf<OtherSink> {
 public:
  using Params = NoParams;
  static constexpr std::string_view kKind = "OtherSink";
  static constexpr std::string_view kDoc = "consumes Other";
  explicit OtherSink(const Params&) {}
  void Process() override {
    Message<Other> m;
    in.Read(m);
  }
  InputPort<Other> in{*this, "in"};
};

/// The test kinds above (BuiltinCatalog() has the shipped ones).
inline const Catalog& TestCatalog() {
  static const Catalog catalog = [] {
    Catalog c;
    c.Add<CounterSource>();
    c.Add<Pass>();
    c.Add<CollectSink>();
    c.Add<SampleAndHold>();
    c.Add<OtherSink>();
    return c;
  }();
  return catalog;
}

}  // namespace vtp::testing
