#pragma once
/// @file
/// The stage API: a stage owns typed ports and a Process() that the executor calls.
///
/// A stage is triggered when one of its `queue` inputs has a message; in Process it
/// reads one message from each triggering input (Read), samples its `latest` inputs
/// (Latest) and emits on its outputs (Emit). A source has no trigger: the executor calls
/// it at each deadline of its period (or as fast as it can when the period is 0).
/// Payload types name themselves with `static constexpr std::string_view kTypeName`,
/// which is how the loader compares port types.

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <typeindex>
#include <utility>
#include <vector>

#include "pipeline/check.h"
#include "pipeline/clock.h"
#include "pipeline/edge.h"
#include "pipeline/event_count.h"
#include "pipeline/message.h"
#include "pipeline/message_pool.h"
#include "pipeline/metrics.h"

namespace vtp {

template <class T>
concept Payload = requires {
  { T::kTypeName } -> std::convertible_to<std::string_view>;
};

/// How an input consumes its edge.
enum class InputMode {
  kQueue,   ///< every message is processed, in order; a message triggers the stage
  kLatest,  ///< sample-and-hold: read the newest when another input triggers
};

class Stage;
class InputPortBase;
class OutputPortBase;

/// Makes the edge "stage.out->stage.in" between two ports of the same type and attaches
/// both ends; the caller owns it. Checks (abort) that the types match and that the
/// input is free: the graph loader has reported those cases as errors already.
std::unique_ptr<EdgeBase> ConnectPorts(OutputPortBase& out, InputPortBase& in, std::size_t capacity,
                                       Overflow overflow);

class PortBase {
 public:
  PortBase(Stage& owner, std::string_view name, std::type_index type, std::string_view type_name)
      : owner_(owner), name_(name), type_(type), type_name_(type_name) {}
  virtual ~PortBase() = default;
  PortBase(const PortBase&) = delete;
  PortBase& operator=(const PortBase&) = delete;

  Stage& owner() const { return owner_; }
  const std::string& name() const { return name_; }
  std::type_index type() const { return type_; }
  std::string_view type_name() const { return type_name_; }

 private:
  Stage& owner_;
  std::string name_;
  std::type_index type_;
  std::string_view type_name_;
};

class InputPortBase : public PortBase {
 public:
  InputPortBase(Stage& owner, std::string_view name, std::type_index type,
                std::string_view type_name, InputMode mode, bool optional);
  InputMode mode() const { return mode_; }
  bool optional() const { return optional_; }
  bool connected() const { return edge_ != nullptr; }
  EdgeBase* edge() const { return edge_; }
  /// A queue input with a message waiting.
  bool HasData() const { return edge_ != nullptr && edge_->HasData(); }

 protected:
  friend std::unique_ptr<EdgeBase> ConnectPorts(OutputPortBase&, InputPortBase&, std::size_t,
                                                Overflow);
  EdgeBase* edge_ = nullptr;

 private:
  InputMode mode_;
  bool optional_;
};

class OutputPortBase : public PortBase {
 public:
  OutputPortBase(Stage& owner, std::string_view name, std::type_index type,
                 std::string_view type_name);
  /// Makes an edge of this port's type; the graph owns it and attaches both ends.
  virtual std::unique_ptr<EdgeBase> MakeEdge(std::string name, std::size_t capacity,
                                             Overflow overflow) = 0;
  const std::vector<EdgeBase*>& edges() const { return edges_; }

 protected:
  friend std::unique_ptr<EdgeBase> ConnectPorts(OutputPortBase&, InputPortBase&, std::size_t,
                                                Overflow);
  std::vector<EdgeBase*> edges_;
};

/// Base of every stage. Not copyable; constructed by the catalog from its parameters.
class alignas(128) Stage {
 public:
  Stage() = default;
  virtual ~Stage() = default;
  Stage(const Stage&) = delete;
  Stage& operator=(const Stage&) = delete;

  /// The catalog name of this stage's type.
  virtual std::string_view kind() const = 0;
  /// Before any thread starts: open files, allocate. May throw ConfigError.
  virtual void Start() {}
  /// One step: read triggering inputs, emit outputs. Must not allocate once warm.
  virtual void Process() = 0;
  /// After the graph has drained: flush sinks, close files.
  virtual void Stop() {}

  /// Sources: nanoseconds between deadlines, 0 to free-run. Non-sources return -1.
  virtual std::int64_t period_ns() const { return -1; }
  /// Sources paced by their data (Replay): the graph time at which the next Process is
  /// due, or -1 to be paced by period_ns(). Read after Start and after each Process.
  virtual std::int64_t NextDeadlineNs() const { return -1; }

  /// A counter particular to one kind of stage (a Record stage's bytes and stalls).
  struct NamedCount {
    std::string_view name;
    std::uint64_t value = 0;
  };
  /// Those counters, for the stats table and JSON; called from any thread, so they
  /// must be relaxed snapshots (Counter::Get).
  virtual std::vector<NamedCount> ExtraCounters() const { return {}; }
  bool is_source() const { return period_ns() >= 0; }
  /// A source that reached the end of its data calls Finish(); the graph then drains.
  void Finish() { end_of_stream_.store(true, std::memory_order_release); }
  /// Sources fed by a thread of their own (SerialTactile's reader): asks for a Process
  /// call now, ahead of the next period deadline (which stays where it was), and wakes
  /// the source's group if it parks (a `poll` group sees it when its sleep ends). Any
  /// thread; requests made before the call merge into one.
  void RequestProcess();
  /// The executor: a request is pending; and taking it.
  bool process_requested() const { return process_requested_.load(std::memory_order_acquire); }
  /// Reads before it exchanges: a locked exchange at every source step waited for the
  /// step's pushes to reach the other cores (a full fence per message).
  bool TakeProcessRequest() {
    return process_requested_.load(std::memory_order_acquire) &&
           process_requested_.exchange(false, std::memory_order_acq_rel);
  }
  /// Set by the executor before Start: the event count the source's group parks on.
  void set_wake(EventCount* wake) { wake_.store(wake, std::memory_order_release); }
  bool end_of_stream() const { return end_of_stream_.load(std::memory_order_acquire); }

  const std::string& name() const { return name_; }
  const std::vector<InputPortBase*>& inputs() const { return inputs_; }
  const std::vector<OutputPortBase*>& outputs() const { return outputs_; }
  const Clock& clock() const { return *clock_; }
  std::int64_t NowNs() const { return clock_->NowNs(); }
  /// UTC = graph time + this, for stamps leaving the process (Clock::utc_offset_ns).
  std::int64_t UtcOffsetNs() const { return clock_->utc_offset_ns(); }
  StageMetrics& metrics() { return metrics_; }
  const StageMetrics& metrics() const { return metrics_; }

  /// Counts malformed runtime data (a NaN taxel, a wrong-size frame) that was skipped.
  void CountBadInput() { metrics_.bad_inputs.Add(); }

  /// origin_ns of the last message read, for sink latency.
  std::int64_t last_read_origin_ns() const { return last_read_origin_ns_; }

  /// Graph time at which the executor began the current Process call, or -1 outside
  /// the executor (a test harness). Inputs use it to time arrivals without a clock read.
  std::int64_t process_start_ns() const { return process_start_ns_; }
  void set_process_start_ns(std::int64_t t) { process_start_ns_ = t; }

  /// Whether the current Process call is timed: its duration and the latencies of what
  /// it reads and emits go into the histograms. The executor times every Nth call
  /// (RunOptions::timing_every); outside the executor every call is timed.
  bool timed() const { return timed_; }
  void set_timed(bool timed) { timed_ = timed; }

  /// Set by the graph (or a test harness) before Start.
  void set_name(std::string name) { name_ = std::move(name); }
  void set_clock(const Clock* clock) { clock_ = clock; }

 private:
  friend class PortBase;
  friend class InputPortBase;
  friend class OutputPortBase;
  template <Payload T>
  friend class InputPort;

  std::string name_;
  const Clock* clock_ = nullptr;
  std::vector<InputPortBase*> inputs_;
  std::vector<OutputPortBase*> outputs_;
  StageMetrics metrics_;
  std::atomic<bool> end_of_stream_{false};
  std::atomic<bool> process_requested_{false};
  std::atomic<EventCount*> wake_{nullptr};
  std::int64_t last_read_origin_ns_ = -1;
  std::int64_t process_start_ns_ = -1;
  bool timed_ = true;
};

/// The base of a stage kind S: supplies kind() from S::kKind, so a stage names its kind
/// once (`class ShearSlip final : public StageOf<ShearSlip>`).
template <class S>
class StageOf : public Stage {
 public:
  std::string_view kind() const final { return S::kKind; }
};

/// A typed input. `queue` inputs Read() every message; `latest` inputs give the newest.
/// Large payloads (kPooledPayload) are read where they lie with ReadInPlace and Latest;
/// Read copies them out.
template <Payload T>
class InputPort final : public InputPortBase {
  static constexpr bool kPooled = kPooledPayload<T>;
  using Slot = PoolSlot<T>;

 public:
  InputPort(Stage& owner, std::string_view name, InputMode mode = InputMode::kQueue,
            bool optional = false)
      : InputPortBase(owner, name, typeid(T), T::kTypeName, mode, optional) {}
  ~InputPort() override {
    if constexpr (kPooled) {
      ReleaseSlot(current_);
      ReleaseSlot(held_);
    }
  }

  /// Copies (moves, for small payloads) the oldest waiting message into `out`; false
  /// when there is none.
  bool Read(Message<T>& out) {
    if constexpr (kPooled) {
      Slot* slot = nullptr;
      if (!PopSlot(slot)) return false;
      out = slot->message;
      ReleaseSlot(slot);
      return true;
    } else {
      if (edge_ == nullptr || !typed().Pop(out)) return false;
      Arrived(out.origin_ns);
      return true;
    }
  }

  /// The oldest waiting message, read in place, or nullptr when there is none. It stays
  /// valid until the next Read, ReadInPlace or Latest on this port.
  const Message<T>* ReadInPlace() {
    if constexpr (kPooled) {
      ReleaseSlot(current_);
      return PopSlot(current_) ? &current_->message : nullptr;
    } else {
      return Read(current_) ? &current_ : nullptr;
    }
  }

  /// The newest message received so far (held across calls), or nullptr if none yet.
  const Message<T>* Latest() {
    if constexpr (kPooled) {
      Slot* slot = nullptr;
      while (edge_ != nullptr && typed().Pop(slot)) {
        if (pool_ == nullptr) pool_ = typed().pool();
        ReleaseSlot(held_);
        held_ = slot;
      }
      return held_ ? &held_->message : nullptr;
    } else {
      if (edge_ != nullptr) {
        bool got = false;
        while (typed().Pop(scratch_)) got = true;
        if (got) held_ = std::move(scratch_);
      }
      return held_ ? &*held_ : nullptr;
    }
  }

 private:
  Edge<T>& typed() { return static_cast<Edge<T>&>(*edge_); }
  void Arrived(std::int64_t origin_ns) {
    Stage& stage = owner();
    if (stage.timed()) {
      const std::int64_t started = stage.process_start_ns();
      typed().metrics().latency_ns.RecordSince(started >= 0 ? started : stage.NowNs(), origin_ns);
    }
    stage.last_read_origin_ns_ = origin_ns;
  }
  bool PopSlot(Slot*& slot) {
    if (edge_ == nullptr || !typed().Pop(slot)) return false;
    if (pool_ == nullptr) pool_ = typed().pool();
    Arrived(slot->message.origin_ns);
    return true;
  }
  void ReleaseSlot(Slot*& slot) {
    if (slot == nullptr) return;
    MessagePool<T>::Release(pool_.get(), slot);
    slot = nullptr;
  }

  struct NoScratch {};
  // Pooled: the slots this port holds (at most one each) and their pool; else copies.
  std::conditional_t<kPooled, Slot*, Message<T>> current_{};
  std::conditional_t<kPooled, Slot*, std::optional<Message<T>>> held_{};
  [[no_unique_address]] std::conditional_t<kPooled, NoScratch, Message<T>> scratch_{};
  std::shared_ptr<MessagePool<T>> pool_;
};

/// A typed output: Emit() sends one message to every connected input. Prepare() and
/// EmitPrepared() build the payload in place (in its pool slot, for large payloads).
template <Payload T>
class OutputPort final : public OutputPortBase {
  static constexpr bool kPooled = kPooledPayload<T>;
  using Slot = PoolSlot<T>;

 public:
  OutputPort(Stage& owner, std::string_view name)
      : OutputPortBase(owner, name, typeid(T), T::kTypeName) {}
  ~OutputPort() override {
    if (prepared_ != nullptr) pool_->Unuse(prepared_);
  }

  /// Stamps, numbers and sends `payload`; origin_ns is the sensor time it derives from.
  void Emit(const T& payload, std::int64_t origin_ns) {
    if constexpr (kPooled) {
      if (edges_.empty()) return Skip();
      Slot* slot = TakeSlot();
      slot->message.payload = payload;
      SendSlot(slot, origin_ns);
    } else {
      Send(payload, origin_ns);
    }
  }
  void Emit(T&& payload, std::int64_t origin_ns) {
    if constexpr (kPooled) {
      if (edges_.empty()) return Skip();
      Slot* slot = TakeSlot();
      slot->message.payload = std::move(payload);
      SendSlot(slot, origin_ns);
    } else {
      Send(std::move(payload), origin_ns);
    }
  }

  /// The payload of the next message, to be filled in place and sent with
  /// EmitPrepared. It holds what an earlier message left there: set every field the
  /// readers use (for a TactileFrame, the header and the first size() values).
  T& Prepare() {
    if constexpr (kPooled) {
      if (edges_.empty()) return unconnected_.payload;
      if (prepared_ == nullptr) prepared_ = TakeSlot();
      return prepared_->message.payload;
    } else {
      return unconnected_.payload;
    }
  }
  /// Sends the payload Prepare() returned.
  void EmitPrepared(std::int64_t origin_ns) {
    if constexpr (kPooled) {
      if (prepared_ == nullptr) return Skip();
      Slot* slot = prepared_;
      prepared_ = nullptr;
      SendSlot(slot, origin_ns);
    } else {
      Send(std::move(unconnected_.payload), origin_ns);
    }
  }

  std::unique_ptr<EdgeBase> MakeEdge(std::string name, std::size_t capacity,
                                     Overflow overflow) override {
    if constexpr (kPooled) {
      if (pool_ == nullptr) {
        pool_ = std::make_shared<MessagePool<T>>();
        pool_->Reserve(1);  // the slot being prepared
      }
      // What the edge holds, plus the reader's in-place message and its latest one.
      pool_->Reserve(capacity + 2);
      return std::make_unique<Edge<T>>(std::move(name), capacity, overflow, pool_);
    } else {
      return std::make_unique<Edge<T>>(std::move(name), capacity, overflow);
    }
  }

 private:
  void Skip() { ++seq_; }
  Slot* TakeSlot() { return pool_->Acquire(); }
  void SendSlot(Slot* slot, std::int64_t origin_ns) {
    Message<T>& m = slot->message;
    m.seq = seq_++;
    m.stamp_ns = owner().NowNs();
    m.origin_ns = origin_ns;
    if (owner().timed()) owner().metrics().latency_ns.RecordSince(m.stamp_ns, origin_ns);
    const std::size_t n = edges_.size();
    slot->refs.store(static_cast<int>(n), std::memory_order_relaxed);
    for (std::size_t i = 0; i < n; ++i) static_cast<Edge<T>*>(edges_[i])->Push(slot);
  }
  /// Small payloads: each edge's message is built in its ring slot (a copy per edge;
  /// an rvalue payload moves into the last).
  template <class P>
  void Send(P&& payload, std::int64_t origin_ns) {
    const std::uint64_t seq = seq_++;
    const std::int64_t stamp_ns = owner().NowNs();
    if (owner().timed()) owner().metrics().latency_ns.RecordSince(stamp_ns, origin_ns);
    const std::size_t n = edges_.size();
    if (n == 0) return;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      static_cast<Edge<T>*>(edges_[i])->Emplace(std::as_const(payload), seq, stamp_ns, origin_ns);
    }
    static_cast<Edge<T>*>(edges_[n - 1])
        ->Emplace(std::forward<P>(payload), seq, stamp_ns, origin_ns);
  }

  std::uint64_t seq_ = 0;
  Message<T> unconnected_;  ///< Prepare's payload for small types and unconnected ports
  std::shared_ptr<MessagePool<T>> pool_;
  Slot* prepared_ = nullptr;
};

}  // namespace vtp
