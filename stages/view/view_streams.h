#pragma once
/// @file
/// The streams of a View stage (view.h): each reads one input port and offers it on one
/// or more channels of the server. A stream of a wire type (wire/wire_type.h) offers
/// the project's protobuf message on "/stage/port"; the types a person looks at add
/// channels in Foxglove's schemas (stages/view/foxglove_convert.h):
///
/// | type           | channels                                                     |
/// |----------------|--------------------------------------------------------------|
/// | TactileFrame   | protobuf; "<topic>/image" foxglove.RawImage (colour map)      |
/// | ContactSet     | protobuf; "<topic>/annotations" on its array's image          |
/// | MarkerPose     | protobuf; "<topic>/annotations" (corners); "<topic>/tf"       |
/// | TrackedPatches | protobuf; "<topic>/annotations"                               |
/// | SensorPose     | protobuf; "<topic>/tf" (X_WS)                                 |
/// | FramePose      | protobuf; "<topic>/tf"                                        |
/// | CameraFrame    | "<topic>/image" foxglove.CompressedImage (JPEG)               |
/// | GreyImage      | "<topic>/image" foxglove.RawImage (mono8)                     |
///
/// Image channels and their annotations are limited to max_rate_hz, every other channel
/// to message_rate_hz (0: none). A message is encoded only for a channel that some
/// client subscribes to and whose limit lets it through.

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include <google/protobuf/message_lite.h>

#include "pipeline/metrics.h"
#include "pipeline/stage.h"
#include "view/foxglove_server.h"

namespace google::protobuf {
class Descriptor;
}  // namespace google::protobuf

namespace vtp {
struct ViewParams;
}  // namespace vtp

namespace vtp::view_internal {

/// What every stream of one View shares.
struct ViewContext {
  view::FoxgloveServer* server = nullptr;
  const ViewParams* params = nullptr;
  std::int64_t utc_offset_ns = 0;  ///< log time (UTC ns) = graph ns + this
  /// Shift of the stamps inside the messages: the graph's own UTC offset, so a message's
  /// header is what DDS and the recording carry (0 under simulated and replayed time).
  std::int64_t header_offset_ns = 0;
  /// Taxel pitch of each tactile array seen so far, by sensor_id (contacts are drawn
  /// on the array's image in taxel units).
  std::map<std::uint32_t, double> pitch_m_of_sensor;
  /// Largest value seen on each array, by sensor_id (the colour map's top when
  /// tactile_full_scale is 0).
  std::map<std::uint32_t, double> peak_of_sensor;
  /// Messages that could not be shown (a frame of zero size), counted by the stage.
  Counter unshowable;
  std::string scratch;  ///< reused serialization buffer
};

/// One advertised channel and its rate limit.
class ViewChannel {
 public:
  ViewChannel(view::ChannelSpec spec, double max_rate_hz);
  void Advertise(view::FoxgloveServer& server) { id_ = server.Advertise(spec_); }
  /// Whether a message stamped `stamp_ns` (graph time) goes out on this channel: a
  /// client subscribes and the rate limit lets it through (it then counts as sent).
  bool Due(const view::FoxgloveServer& server, std::int64_t stamp_ns);
  /// Serializes `message` and publishes it with log time stamp_ns + the UTC offset.
  void Publish(ViewContext& context, std::int64_t stamp_ns,
               const google::protobuf::MessageLite& message);
  /// Publishes bytes already serialized.
  void PublishBytes(ViewContext& context, std::int64_t stamp_ns, std::string_view bytes);
  view::ChannelId id() const { return id_; }
  const std::string& topic() const { return spec_.topic; }

 private:
  view::ChannelSpec spec_;
  std::int64_t min_interval_ns_ = 0;
  std::int64_t last_sent_ns_ = 0;
  bool sent_any_ = false;
  view::ChannelId id_ = 0;
};

class ViewStream {
 public:
  virtual ~ViewStream() = default;
  virtual void Advertise(view::FoxgloveServer& server) = 0;
  /// Reads one message if one waits and publishes it on the channels that are due;
  /// false when none waited.
  virtual bool Pump(ViewContext& context) = 0;
};

/// "left_slip.contacts" -> "/left_slip/contacts" (ROS 2 topic style).
std::string TopicOf(std::string_view stream);
/// A protobuf channel of `message` (schema: its FileDescriptorSet with imports).
view::ChannelSpec ProtobufChannel(std::string topic, const google::protobuf::Descriptor& message);

/// Whether View can offer a stream of this in-process type (a wire type or one above).
bool IsViewableType(std::string_view type);
/// "CameraFrame, ContactSet, ...", for error messages.
std::string ViewableTypeNames();
/// The stream of `type` reading the input port `stream` of `owner` (nullptr for a
/// type IsViewableType rejects).
std::unique_ptr<ViewStream> MakeViewStream(Stage& owner, const std::string& stream,
                                           const std::string& type, const std::string& topic,
                                           const ViewParams& params);

}  // namespace vtp::view_internal
