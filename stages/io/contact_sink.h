#pragma once
/// @file
/// ContactSink: the end of a tactile contact chain (ContactFeatures → ShearSlip). It
/// counts the contact sets and events it receives, optionally prints a one-line summary
/// every N contact sets and every event, and keeps a checksum of all of it, which is how
/// tests compare two runs bit for bit.
///
/// A call of Process reads at most one message from each input that has one (the
/// executor triggers the stage when either queue has data and batches the calls), so
/// neither input can starve the other.
///
/// Ports: in `contacts` (ContactSet, queue), in `events` (TactileEvent, queue, optional).
///
///   sink:
///     kind: ContactSink
///     params: {print_every: 0}

#include <cstdint>
#include <string_view>

#include "pipeline/stage.h"
#include "stages/tactile/tactile_frame.h"

namespace vtp {

struct ContactSinkParams {
  std::int64_t print_every = 0;

  template <class V>
  void Visit(V& v) {
    v("print_every", print_every,
      "print a summary every N contact sets, and every event; 0: silent")
        .NonNegative();
  }
};

class ContactSink final : public StageOf<ContactSink> {
 public:
  using Params = ContactSinkParams;
  static constexpr std::string_view kKind = "ContactSink";
  static constexpr std::string_view kDoc =
      "consumes contact sets and tactile events; counts them, prints a summary every N "
      "sets and every event, keeps a checksum";

  explicit ContactSink(const Params& p) : p_(p) {}
  void Process() override;

  /// Contact sets received (empty ones included).
  std::uint64_t contact_sets() const { return contact_sets_; }
  /// Contacts received, summed over the sets.
  std::uint64_t contacts_received() const { return contacts_; }
  /// Sets holding at least one contact.
  std::uint64_t sets_with_contact() const { return sets_with_contact_; }
  /// kSlipStarted events received (SLIP is a flag of the events, not of ContactSet).
  std::uint64_t slip_starts() const { return slip_starts_; }
  std::uint64_t events_received() const { return events_; }
  /// FNV-1a over every field of every message received, in arrival order per input.
  std::uint64_t checksum() const { return hash_; }
  /// The array flags of the last event (kFlagSearch before any).
  std::uint32_t flags() const { return flags_; }

  InputPort<ContactSet> contacts{*this, "contacts"};
  InputPort<TactileEvent> events{*this, "events", InputMode::kQueue, /*optional=*/true};

 private:
  void Add(const void* data, std::size_t n);
  void OnContacts(const Message<ContactSet>& m);
  void OnEvent(const Message<TactileEvent>& m);

  Params p_;
  Message<ContactSet> set_;
  Message<TactileEvent> event_;
  std::uint64_t contact_sets_ = 0;
  std::uint64_t contacts_ = 0;
  std::uint64_t sets_with_contact_ = 0;
  std::uint64_t slip_starts_ = 0;
  std::uint64_t events_ = 0;
  std::uint32_t flags_ = kFlagSearch;
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

}  // namespace vtp
