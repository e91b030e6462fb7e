#pragma once
/// @file
/// ProtoWireType<T, Proto>: the WireType of an in-process payload T whose protobuf
/// message is Proto, through the converters `void ToProto(const T&, Proto*)` and
/// `bool FromProto(const Proto&, T*, std::string*)` of schemas/*_convert.h.
///
/// Wire types are shared singletons used from any executor thread at once, so they hold
/// no mutable state: the scratch Message<T>, payload and Proto each call needs are
/// thread_local (one set per thread and type), and parsing happens on an arena in a
/// per-thread block. Once warm, a call allocates nothing: ToProto overwrites every
/// field of the reused proto (strings and repeated fields keep their capacity),
/// SerializeToString reuses `bytes` (ReadMessage hands the proto itself to a caller that
/// serializes into its own buffer), and a parse fits the 256 KiB arena block.

#include <climits>
#include <memory>
#include <string>
#include <string_view>
#include <typeinfo>

#include <google/protobuf/arena.h>

#include "pipeline/check.h"
#include "pipeline/stage.h"
#include "stages/io/wire_type.h"
#include "vtp/header.pb.h"

namespace vtp::io {

namespace internal {
/// This thread's scratch block for parse arenas (256 KiB, made on first use), or a null
/// block when this thread already holds it (a nested parse then uses the heap).
class ArenaBlockLease {
 public:
  ArenaBlockLease();
  ~ArenaBlockLease();
  ArenaBlockLease(const ArenaBlockLease&) = delete;
  ArenaBlockLease& operator=(const ArenaBlockLease&) = delete;
  char* data() const { return data_; }
  std::size_t size() const { return size_; }

 private:
  char* data_ = nullptr;
  std::size_t size_ = 0;
};
}  // namespace internal

template <Payload T, class Proto>
class ProtoWireType final : public WireType {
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
                      std::string& bytes, WireEnvelope& envelope) const override {
    const Proto* proto = ReadProto(input, source, frame_id, envelope);
    if (proto == nullptr) return false;
    // Cannot fail for these messages (no required fields, far below 2 GiB).
    VTP_CHECK(proto->SerializeToString(&bytes));
    return true;
  }

  const google::protobuf::MessageLite* ReadMessage(InputPortBase& input, std::string_view source,
                                                   std::string_view frame_id,
                                                   WireEnvelope& envelope) const override {
    return ReadProto(input, source, frame_id, envelope);
  }

  bool Discard(InputPortBase& input) const override {
    VTP_CHECK(input.type() == typeid(T));
    static thread_local Message<T> message;
    return static_cast<InputPort<T>&>(input).Read(message);
  }

  bool EmitParsed(OutputPortBase& output, std::string_view bytes,
                  WireEnvelope& envelope) const override {
    VTP_CHECK(output.type() == typeid(T));
    static thread_local T payload;
    if (!Parse(bytes, payload, &envelope, nullptr)) return false;
    static_cast<OutputPort<T>&>(output).Emit(payload, envelope.origin_ns);
    return true;
  }

  bool Validate(std::string_view bytes, std::string* why) const override {
    static thread_local T payload;
    return Parse(bytes, payload, nullptr, why);
  }

 private:
  static const Proto* ReadProto(InputPortBase& input, std::string_view source,
                                std::string_view frame_id, WireEnvelope& envelope) {
    VTP_CHECK(input.type() == typeid(T));
    static thread_local Message<T> message;
    static thread_local Proto proto;
    if (!static_cast<InputPort<T>&>(input).Read(message)) return nullptr;
    ToProto(message.payload, &proto);
    v1::Header* header = proto.mutable_header();
    header->set_seq(message.seq);
    header->set_stamp_ns(message.stamp_ns);
    header->set_origin_ns(message.origin_ns);
    header->set_frame_id(frame_id.data(), frame_id.size());
    header->set_source(source.data(), source.size());
    envelope = {message.seq, message.stamp_ns, message.origin_ns};
    return &proto;
  }

  // Parses into a message on an arena whose first block is this thread's scratch block:
  // protobuf's Clear() (called by every Parse) frees sub-messages off an arena, so a
  // reused heap message would allocate its header on every call.
  static bool Parse(std::string_view bytes, T& payload, WireEnvelope* envelope, std::string* why) {
    internal::ArenaBlockLease block;
    google::protobuf::ArenaOptions options;
    options.initial_block = block.data();
    options.initial_block_size = block.size();
    google::protobuf::Arena arena(options);
    Proto* proto = google::protobuf::Arena::CreateMessage<Proto>(&arena);
    if (bytes.size() > static_cast<std::size_t>(INT_MAX) ||
        !proto->ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
      if (why != nullptr) {
        *why = std::to_string(bytes.size()) + " bytes are not a valid " +
               Proto::descriptor()->full_name();
      }
      return false;
    }
    if (!FromProto(*proto, &payload, why)) return false;
    if (envelope != nullptr) {
      const v1::Header& header = proto->header();
      *envelope = {header.seq(), header.stamp_ns(), header.origin_ns()};
    }
    return true;
  }
};

}  // namespace vtp::io
