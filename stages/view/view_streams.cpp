#include "stages/view/view_streams.h"

#include <cmath>
#include <limits>
#include <utility>

#include "record/schema_set.h"
#include "stages/view/view.h"
#include "stages/view/view_visual_streams.h"
#include "wire/wire_type.h"

namespace vtp::view_internal {

ViewChannel::ViewChannel(view::ChannelSpec spec, double max_rate_hz) : spec_(std::move(spec)) {
  if (max_rate_hz > 0)
    min_interval_ns_ = static_cast<std::int64_t>(std::llround(1e9 / max_rate_hz));
}

bool ViewChannel::Due(const view::FoxgloveServer& server, std::int64_t stamp_ns) {
  if (!server.HasSubscribers(id_)) return false;
  if (min_interval_ns_ > 0 && sent_any_ && stamp_ns - last_sent_ns_ < min_interval_ns_) {
    return false;
  }
  sent_any_ = true;
  last_sent_ns_ = stamp_ns;
  return true;
}

void ViewChannel::Publish(ViewContext& context, std::int64_t stamp_ns,
                          const google::protobuf::MessageLite& message) {
  message.SerializeToString(&context.scratch);
  PublishBytes(context, stamp_ns, context.scratch);
}

void ViewChannel::PublishBytes(ViewContext& context, std::int64_t stamp_ns,
                               std::string_view bytes) {
  const std::int64_t utc_ns = stamp_ns + context.utc_offset_ns;
  context.server->Publish(id_, static_cast<std::uint64_t>(std::max<std::int64_t>(utc_ns, 0)),
                          bytes);
}

std::string TopicOf(std::string_view stream) {
  std::string topic = "/";
  for (char c : stream) topic += c == '.' ? '/' : c;
  return topic;
}

view::ChannelSpec ProtobufChannel(std::string topic, const google::protobuf::Descriptor& message) {
  view::ChannelSpec spec;
  spec.topic = std::move(topic);
  spec.encoding = "protobuf";
  spec.schema_name = message.full_name();
  spec.schema = record::BuildDescriptorSet({&message});
  spec.schema_encoding = "protobuf";
  return spec;
}

namespace {

/// A stream of a wire type with no picture: its protobuf message only, serialized
/// straight from the port (WireType::ReadSerialized).
class WireStream final : public ViewStream {
 public:
  WireStream(Stage& owner, const std::string& stream, const io::WireType& type,
             const std::string& topic, const ViewParams& params)
      : type_(type),
        input_(type.MakeInput(owner, stream)),
        source_(stream),
        channel_(ProtobufChannel(topic, type.descriptor()), params.message_rate_hz) {}

  void Advertise(view::FoxgloveServer& server) override { channel_.Advertise(server); }

  bool Pump(ViewContext& context) override {
    if (!input_->HasData()) return false;
    if (!context.server->HasSubscribers(channel_.id())) return type_.Discard(*input_);
    io::WireEnvelope envelope;
    if (!type_.ReadSerialized(*input_, source_, "", context.scratch, envelope,
                              context.header_offset_ns)) {
      return false;
    }
    if (channel_.Due(*context.server, envelope.stamp_ns)) {
      channel_.PublishBytes(context, envelope.stamp_ns, context.scratch);
    }
    return true;
  }

 private:
  const io::WireType& type_;
  std::unique_ptr<InputPortBase> input_;
  std::string source_;
  ViewChannel channel_;
};

}  // namespace

bool IsViewableType(std::string_view type) {
  return IsVisualType(type) || io::FindWireType(type) != nullptr;
}

std::string ViewableTypeNames() { return VisualOnlyTypeNames() + ", " + io::WireTypeNames(); }

std::unique_ptr<ViewStream> MakeViewStream(Stage& owner, const std::string& stream,
                                           const std::string& type, const std::string& topic,
                                           const ViewParams& params) {
  if (IsVisualType(type)) return MakeVisualStream(owner, stream, type, topic, params);
  const io::WireType* wire = io::FindWireType(type);
  if (wire == nullptr) return nullptr;
  return std::make_unique<WireStream>(owner, stream, *wire, topic, params);
}

}  // namespace vtp::view_internal
