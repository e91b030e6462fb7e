#pragma once
/// @file
/// ProtoWireType<T, Proto>: the WireType of an in-process payload T whose protobuf
/// message is Proto, through the converters `void ToProto(const T&, Proto*)` and
/// `bool FromProto(const Proto&, T*, std::string*)` of schemas/*_convert.h.
///
/// Wire types are shared singletons used from any executor thread at once, so they hold
/// no mutable state: the scratch Message<T>, payload and Proto each call needs are
/// thread_local (one set per thread and type), and parsing happens on a per-thread,
/// per-type arena. Once warm, a call allocates nothing: ToProto overwrites every
/// field of the reused proto (strings and repeated fields keep their capacity),
/// ReadSerialized reuses the capacity of `bytes` (ReadEncoding lets a caller write into
/// its own buffer), and a parse reuses a per-thread arena message (internal::ParseArena).
///
/// A third parameter `Fast` (ContactSetWire, TwistWire) gives a type a hand-written
/// codec of the same bytes: ReadEncoding and ReadSerialized then encode straight from the
/// payload, and a parse tries Fast::Decode first and goes the protobuf way only when it
/// declines (a reject, whose reason protobuf and FromProto then give, or a rare form).

#include <climits>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <typeinfo>

#include <google/protobuf/arena.h>
#include <google/protobuf/message_lite.h>

#include "pipeline/check.h"
#include "pipeline/stage.h"
#include "vtp/fusion.pb.h"
#include "vtp/grasp.pb.h"
#include "vtp/header.pb.h"
#include "wire/wire_type.h"

namespace vtp::io {

namespace internal {
/// This thread's parse arena for one message type: a reused message on an arena whose
/// first block (kBlockBytes, made on first use) is owned here. Parsing into the reused
/// message only bump-allocates (protobuf's Clear() on an arena message drops sub-messages
/// without freeing them), and the arena is reset once half the block is used, so a parse
/// of a message up to kBlockBytes / 2 allocates nothing and costs no arena set-up.
template <class Proto>
class ParseArena {
 public:
  static constexpr std::size_t kBlockBytes = 256 * 1024;
  ParseArena() : arena_(Options(block_.get())) {}
  ParseArena(const ParseArena&) = delete;
  ParseArena& operator=(const ParseArena&) = delete;

  /// A message to parse into; its previous content is garbage.
  Proto& Fresh() {
    if (proto_ == nullptr || arena_.SpaceUsed() > kBlockBytes / 2) {
      arena_.Reset();
      proto_ = google::protobuf::Arena::CreateMessage<Proto>(&arena_);
    }
    return *proto_;
  }

 private:
  static google::protobuf::ArenaOptions Options(char* block) {
    google::protobuf::ArenaOptions options;
    options.initial_block = block;
    options.initial_block_size = kBlockBytes;
    return options;
  }
  std::unique_ptr<char[]> block_ = std::make_unique<char[]>(kBlockBytes);
  google::protobuf::Arena arena_;  // destroyed before block_
  Proto* proto_ = nullptr;
};

/// The encoding of a filled protobuf message (the types without a hand-written codec):
/// the bytes SerializeToString writes, which sizes and serializes the same way. No size
/// check: the wire types' messages are far below protobuf's 2 GiB limit.
class ProtoEncoding final : public WireEncoding {
 public:
  void Set(const google::protobuf::MessageLite& message) {
    message_ = &message;
    size_ = message.ByteSizeLong();
  }
  std::size_t size() const override { return size_; }
  void EncodeTo(std::uint8_t* out) const override {
    // ByteSizeLong (in Set) cached the sizes this relies on.
    message_->SerializeWithCachedSizesToArray(out);
  }

 private:
  const google::protobuf::MessageLite* message_ = nullptr;
  std::size_t size_ = 0;
};
}  // namespace internal

/// Adds `delta_ns` to the times a payload carries besides its header's (graph times of
/// an event); the other messages have none.
inline void ShiftPayloadTimes(google::protobuf::MessageLite&, std::int64_t) {}
inline void ShiftPayloadTimes(v1::FusionState& m, std::int64_t delta_ns) {
  m.set_phase_entered_ns(m.phase_entered_ns() + delta_ns);
}
inline void ShiftPayloadTimes(v1::PhaseEvent& m, std::int64_t delta_ns) {
  m.set_time_ns(m.time_ns() + delta_ns);
}

/// `message` as its protobuf message Proto: ToProto of the payload, and the header from
/// the envelope with `source` ("stage.port") and `frame_id`, every time shifted by
/// `utc_offset_ns` (wire_type.h). Overwrites every field of `out`, so a reused message
/// allocates nothing once warm.
template <Payload T, class Proto>
void ToProtoWithHeader(const Message<T>& message, std::string_view source,
                       std::string_view frame_id, Proto* out, std::int64_t utc_offset_ns = 0) {
  ToProto(message.payload, out);
  if (utc_offset_ns != 0) ShiftPayloadTimes(*out, utc_offset_ns);
  v1::Header* header = out->mutable_header();
  header->set_seq(message.seq);
  header->set_stamp_ns(message.stamp_ns + utc_offset_ns);
  header->set_origin_ns(message.origin_ns + utc_offset_ns);
  header->set_frame_id(frame_id.data(), frame_id.size());
  header->set_source(source.data(), source.size());
}

/// ProtoWireType's third parameter for types without a hand-written codec.
struct NoFastWire {};

template <Payload T, class Proto, class Fast = NoFastWire>
class ProtoWireType final : public WireType {
  static constexpr bool kFast = !std::is_same_v<Fast, NoFastWire>;

 public:
  std::string_view type_name() const override { return T::kTypeName; }
  const google::protobuf::Descriptor& descriptor() const override { return *Proto::descriptor(); }

  std::unique_ptr<InputPortBase> MakeInput(Stage& owner, std::string_view name,
                                           InputMode mode = InputMode::kQueue) const override {
    return std::make_unique<InputPort<T>>(owner, name, mode);
  }
  std::unique_ptr<OutputPortBase> MakeOutput(Stage& owner, std::string_view name) const override {
    return std::make_unique<OutputPort<T>>(owner, name);
  }

  bool ReadSerialized(InputPortBase& input, std::string_view source, std::string_view frame_id,
                      std::string& bytes, WireEnvelope& envelope,
                      std::int64_t utc_offset_ns = 0) const override {
    const WireEncoding* encoding = ReadEncoding(input, source, frame_id, envelope, utc_offset_ns);
    if (encoding == nullptr) return false;
    bytes.resize(encoding->size());  // keeps the capacity
    encoding->EncodeTo(reinterpret_cast<std::uint8_t*>(bytes.data()));
    return true;
  }

  const WireEncoding* ReadEncoding(InputPortBase& input, std::string_view source,
                                   std::string_view frame_id, WireEnvelope& envelope,
                                   std::int64_t utc_offset_ns = 0) const override {
    if constexpr (kFast) {
      const Message<T>* message = ReadOne(input, envelope, utc_offset_ns);
      if (message == nullptr) return nullptr;
      static thread_local typename Fast::Encoding encoding;
      encoding.Set(*message, source, frame_id, utc_offset_ns);
      return &encoding;
    } else {
      const Proto* proto = ReadProto(input, source, frame_id, envelope, utc_offset_ns);
      if (proto == nullptr) return nullptr;
      static thread_local internal::ProtoEncoding encoding;
      encoding.Set(*proto);
      return &encoding;
    }
  }

  /// As ReadSerialized, but returns the filled protobuf message (ToProto and the header)
  /// instead of its bytes, for comparing the generic path with a codec (dds_bench
  /// --codec). This thread's reused message of this type: valid until this thread's next
  /// Read* (ReadMessage, ReadEncoding, ReadSerialized) of this type, and, as those, it
  /// ends what an earlier one returned. nullptr when nothing waits.
  const google::protobuf::MessageLite* ReadMessage(InputPortBase& input, std::string_view source,
                                                   std::string_view frame_id,
                                                   WireEnvelope& envelope) const {
    return ReadProto(input, source, frame_id, envelope, 0);
  }

  bool Discard(InputPortBase& input) const override {
    VTP_CHECK(input.type() == typeid(T));
    static thread_local Message<T> message;
    return static_cast<InputPort<T>&>(input).Read(message);
  }

  bool EmitParsed(OutputPortBase& output, std::string_view bytes, WireEnvelope& envelope,
                  std::int64_t utc_offset_ns = 0,
                  std::int64_t absent_origin_ns = kOriginAsWritten) const override {
    VTP_CHECK(output.type() == typeid(T));
    static thread_local T payload;
    if (!Parse(bytes, payload, &envelope, nullptr, utc_offset_ns)) return false;
    const bool absent = envelope.origin_ns == 0 && absent_origin_ns != kOriginAsWritten;
    static_cast<OutputPort<T>&>(output).Emit(
        payload, absent ? absent_origin_ns : envelope.origin_ns - utc_offset_ns);
    return true;
  }

  bool Validate(std::string_view bytes, std::string* why) const override {
    static thread_local T payload;
    return Parse(bytes, payload, nullptr, why, 0);
  }

 private:
  // Reads the oldest message waiting on `input` into this thread's reused Message<T> of
  // the type (valid until the next Read* of this type) and copies its envelope, times
  // shifted by `utc_offset_ns`. nullptr when nothing waits.
  static const Message<T>* ReadOne(InputPortBase& input, WireEnvelope& envelope,
                                   std::int64_t utc_offset_ns) {
    VTP_CHECK(input.type() == typeid(T));
    static thread_local Message<T> message;
    if (!static_cast<InputPort<T>&>(input).Read(message)) return nullptr;
    envelope = {message.seq, message.stamp_ns + utc_offset_ns, message.origin_ns + utc_offset_ns};
    return &message;
  }

  // ReadOne, then ToProto and the header into this thread's reused Proto of the type.
  static const Proto* ReadProto(InputPortBase& input, std::string_view source,
                                std::string_view frame_id, WireEnvelope& envelope,
                                std::int64_t utc_offset_ns) {
    const Message<T>* message = ReadOne(input, envelope, utc_offset_ns);
    if (message == nullptr) return nullptr;
    static thread_local Proto proto;
    ToProtoWithHeader(*message, source, frame_id, &proto, utc_offset_ns);
    return &proto;
  }

  // Parses into this thread's reused arena message of the type (internal::ParseArena).
  // Parse does not nest for one type on one thread (FromProto parses nothing); should it
  // ever, the inner call parses into a message of its own on the heap.
  static bool Parse(std::string_view bytes, T& payload, WireEnvelope* envelope, std::string* why,
                    std::int64_t utc_offset_ns) {
    if constexpr (kFast) {  // ContactSet and Twist carry no times besides the header's
      WireEnvelope ignored;
      if (Fast::Decode(bytes, payload, envelope != nullptr ? *envelope : ignored)) return true;
    }
    static thread_local internal::ParseArena<Proto> scratch;
    static thread_local bool busy = false;
    if (busy) {
      Proto own;
      return ParseInto(own, bytes, payload, envelope, why, utc_offset_ns);
    }
    struct Busy {
      Busy() { busy = true; }
      ~Busy() { busy = false; }
    } guard;
    return ParseInto(scratch.Fresh(), bytes, payload, envelope, why, utc_offset_ns);
  }

  static bool ParseInto(Proto& message, std::string_view bytes, T& payload, WireEnvelope* envelope,
                        std::string* why, std::int64_t utc_offset_ns) {
    Proto* proto = &message;
    if (bytes.size() > static_cast<std::size_t>(INT_MAX) ||
        !proto->ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
      if (why != nullptr) {
        *why = std::to_string(bytes.size()) + " bytes are not a valid " +
               Proto::descriptor()->full_name();
      }
      return false;
    }
    if (utc_offset_ns != 0) ShiftPayloadTimes(*proto, -utc_offset_ns);
    if (!FromProto(*proto, &payload, why)) return false;
    if (envelope != nullptr) {
      const v1::Header& header = proto->header();
      *envelope = {header.seq(), header.stamp_ns(), header.origin_ns()};
    }
    return true;
  }
};

}  // namespace vtp::io
