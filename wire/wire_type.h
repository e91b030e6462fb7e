#pragma once
/// @file
/// The wire-type registry: every in-process payload that can leave the process (DDS,
/// .vtlog files) has one WireType, which knows its protobuf message and can make typed
/// ports of it and move messages between those ports and protobuf bytes. DdsPublish,
/// DdsSubscribe, Record and Replay are written once against this interface, and the
/// graph loader infers the type of a `publish:` or `record:` entry from the port it
/// reads (the payload's kTypeName).
///
/// Bytes are the serialized protobuf message of the type (schemas/vtp/*.proto), whose
/// first field is `vtp.v1.Header header = 1` carrying seq, stamp_ns, origin_ns,
/// frame_id and source.
///
/// Times in the bytes are on the clock of what leaves the process: graph time plus
/// `utc_offset_ns` (Stage::UtcOffsetNs(): UTC in a real-time run, 0 under simulated and
/// replayed clocks). The header's stamps and the payload's own times (FusionState's
/// phase_entered_ns, PhaseEvent's time_ns) are shifted on the way out and back on the
/// way in.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/stage.h"

namespace google::protobuf {
class Descriptor;
}  // namespace google::protobuf

namespace vtp::io {

/// Envelope fields of a message read from or written to bytes.
struct WireEnvelope {
  std::uint64_t seq = 0;
  std::int64_t stamp_ns = 0;
  std::int64_t origin_ns = 0;
};

/// The protobuf bytes of one message read off a port, of a size known before they are
/// written, so that a writer can put them straight into its own buffer (DdsPublish into
/// the DDS payload).
class WireEncoding {
 public:
  /// Bytes EncodeTo writes.
  virtual std::size_t size() const = 0;
  /// Writes exactly size() bytes to `out`.
  virtual void EncodeTo(std::uint8_t* out) const = 0;

 protected:
  ~WireEncoding() = default;
};

class WireType {
 public:
  virtual ~WireType() = default;

  /// The in-process payload's kTypeName, e.g. "ContactSet".
  virtual std::string_view type_name() const = 0;
  /// The protobuf message, e.g. vtp.v1.ContactSet (full_name(), file() for schemas).
  virtual const google::protobuf::Descriptor& descriptor() const = 0;
  /// The DDS type name, "vtp::" + the message name (docs/schemas.md), e.g. "vtp::ContactSet".
  std::string dds_type_name() const;

  /// A port of this type on `owner` (which keeps it registered; the caller owns it).
  virtual std::unique_ptr<InputPortBase> MakeInput(Stage& owner, std::string_view name,
                                                   InputMode mode = InputMode::kQueue) const = 0;
  virtual std::unique_ptr<OutputPortBase> MakeOutput(Stage& owner, std::string_view name) const = 0;

  /// Reads the oldest message waiting on `input` (a port made by MakeInput) and
  /// serializes it into `bytes` (replacing its content; capacity is reused). `source`
  /// ("stage.port") and `frame_id` go into the header, its times shifted by
  /// `utc_offset_ns`; `envelope` gets the header's fields as written. False when nothing
  /// waits.
  virtual bool ReadSerialized(InputPortBase& input, std::string_view source,
                              std::string_view frame_id, std::string& bytes, WireEnvelope& envelope,
                              std::int64_t utc_offset_ns = 0) const = 0;

  /// As ReadSerialized, but returns the message's encoding for the caller to write into
  /// its own buffer. ContactSet and Twist encode straight from the payload
  /// (contact_set_wire.h, twist_wire.h; the same bytes as protobuf's), the other types
  /// through their protobuf message. This thread's reused object of this type: valid
  /// until this thread's next ReadEncoding or ReadSerialized of this type, and while
  /// `source` and `frame_id` are. nullptr when nothing waits.
  virtual const WireEncoding* ReadEncoding(InputPortBase& input, std::string_view source,
                                           std::string_view frame_id, WireEnvelope& envelope,
                                           std::int64_t utc_offset_ns = 0) const = 0;

  /// Reads and drops the oldest message waiting on `input` (rate decimation). False
  /// when nothing waits.
  virtual bool Discard(InputPortBase& input) const = 0;

  /// Parses `bytes` as this type and emits the payload on `output` (a port made by
  /// MakeOutput) with the recorded origin_ns, its times shifted back by `utc_offset_ns`
  /// (envelope gets the header's fields as read). A header whose origin_ns is 0 (absent:
  /// proto3 cannot tell them apart) is emitted with `absent_origin_ns` as its origin
  /// unless that is kOriginAsWritten (DdsSubscribe gives the sample's arrival, so
  /// latency is not measured from time 0). False, emitting nothing, when the bytes are
  /// not a valid message of this type (the checks Validate makes).
  static constexpr std::int64_t kOriginAsWritten = INT64_MIN;
  virtual bool EmitParsed(OutputPortBase& output, std::string_view bytes, WireEnvelope& envelope,
                          std::int64_t utc_offset_ns = 0,
                          std::int64_t absent_origin_ns = kOriginAsWritten) const = 0;

  /// Whether `bytes` are a valid message of this type (parses and passes FromProto's
  /// checks), emitting nothing; on false, `why` (when given) says what is wrong. For
  /// callers that report bad samples or records with a reason.
  virtual bool Validate(std::string_view bytes, std::string* why = nullptr) const = 0;
};

/// By in-process type name ("ContactSet"), or nullptr.
const WireType* FindWireType(std::string_view type_name);
/// By protobuf full name ("vtp.v1.ContactSet") or DDS type name ("vtp::ContactSet").
const WireType* FindWireTypeByWireName(std::string_view name);
/// Every registered type, in a fixed order.
const std::vector<const WireType*>& AllWireTypes();
/// "ContactSet, MarkerPose, ...", for error messages that list what is allowed.
std::string WireTypeNames();

/// The `streams` and `types` parameters of a stage with one port per recorded stream
/// (Record, Replay): one type per stream, names non-empty and unique, every type a wire
/// type. Throws ConfigError naming the parameter otherwise.
void RequireStreamTypes(const std::vector<std::string>& streams,
                        const std::vector<std::string>& types);

}  // namespace vtp::io
