#include "stages/view/view_visual_streams.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "schemas/fusion_payloads_convert.h"
#include "schemas/tactile_convert.h"
#include "schemas/vision_convert.h"
#include "stages/view/foxglove_convert.h"
#include "stages/view/view.h"
#include "wire/proto_wire_type.h"

namespace vtp::view_internal {
namespace {

template <class Proto>
const google::protobuf::Descriptor& DescriptorOf() {
  return *Proto::descriptor();
}

/// A stream that reads its payload itself (to draw it) and offers the project's
/// protobuf message too (Proto = void: none, for the image types with no wire type).
template <Payload T, class Proto>
class VisualStream : public ViewStream {
 public:
  VisualStream(Stage& owner, const std::string& stream, const std::string& topic,
               const ViewParams& params)
      : input_(owner, stream), source_(stream), topic_(topic), params_(params) {
    if constexpr (!std::is_void_v<Proto>) {
      proto_channel_ = std::make_unique<ViewChannel>(ProtobufChannel(topic_, DescriptorOf<Proto>()),
                                                     params.message_rate_hz);
    }
  }

  void Advertise(view::FoxgloveServer& server) override {
    if (proto_channel_) proto_channel_->Advertise(server);
    for (ViewChannel* c : extra_) c->Advertise(server);
  }

  bool Pump(ViewContext& context) override {
    if (!input_.HasData()) return false;
    if (!AnySubscribed(*context.server)) {
      input_.Read(message_);  // nobody looks: read and drop, encode nothing
      Observe(context, message_.payload);
      return true;
    }
    if (!input_.Read(message_)) return false;
    Observe(context, message_.payload);
    if constexpr (!std::is_void_v<Proto>) {
      if (proto_channel_->Due(*context.server, message_.stamp_ns)) {
        io::ToProtoWithHeader(message_, source_, "", &proto_, context.header_offset_ns);
        proto_channel_->Publish(context, message_.stamp_ns, proto_);
      }
    }
    Draw(context, message_);
    return true;
  }

 protected:
  /// A channel in a Foxglove schema beside the protobuf one; `image`: limited to
  /// max_rate_hz (else message_rate_hz).
  ViewChannel& AddChannel(const std::string& suffix, const google::protobuf::Descriptor& schema,
                          bool image) {
    owned_.push_back(
        std::make_unique<ViewChannel>(ProtobufChannel(topic_ + suffix, schema),
                                      image ? params_.max_rate_hz : params_.message_rate_hz));
    extra_.push_back(owned_.back().get());
    return *owned_.back();
  }
  /// Publishes `message` on `channel` when due, after `fill` made it; a fill that fails
  /// counts the message as unshowable.
  template <class M, class Fill>
  void Offer(ViewContext& context, ViewChannel& channel, M& message, Fill fill) {
    if (!channel.Due(*context.server, message_.stamp_ns)) return;
    if (!fill(UtcNs(context), &message)) {
      context.unshowable.Add();
      return;
    }
    channel.Publish(context, message_.stamp_ns, message);
  }
  std::int64_t UtcNs(const ViewContext& context) const {
    return message_.stamp_ns + context.utc_offset_ns;
  }
  /// Called for every message, also when nobody subscribes (state other streams use).
  virtual void Observe(ViewContext&, const T&) {}
  virtual void Draw(ViewContext& context, const Message<T>& message) = 0;
  const ViewParams& params() const { return params_; }

 private:
  bool AnySubscribed(const view::FoxgloveServer& server) const {
    if (proto_channel_ && server.HasSubscribers(proto_channel_->id())) return true;
    return std::any_of(extra_.begin(), extra_.end(),
                       [&](const ViewChannel* c) { return server.HasSubscribers(c->id()); });
  }

  InputPort<T> input_;
  Message<T> message_;
  std::string source_;
  std::string topic_;
  const ViewParams& params_;
  std::unique_ptr<ViewChannel> proto_channel_;
  struct NoProto {};
  std::conditional_t<std::is_void_v<Proto>, NoProto, Proto> proto_;
  std::vector<std::unique_ptr<ViewChannel>> owned_;
  std::vector<ViewChannel*> extra_;
};

std::string TactileFrameId(std::uint32_t sensor_id) {
  return "tactile_" + std::to_string(sensor_id);
}
std::string CameraFrameId(std::uint32_t camera_id) { return "camera_" + std::to_string(camera_id); }

class TactileFrameStream final : public VisualStream<TactileFrame, v1::TactileFrame> {
 public:
  TactileFrameStream(Stage& owner, const std::string& stream, const std::string& topic,
                     const ViewParams& params)
      : VisualStream(owner, stream, topic, params),
        image_(AddChannel("/image", *foxglove::RawImage::descriptor(), true)) {}

 private:
  void Observe(ViewContext& context, const TactileFrame& f) override {
    context.pitch_m_of_sensor[f.sensor_id] = f.pitch_m;
    double& peak = context.peak_of_sensor[f.sensor_id];
    for (int i = 0; i < std::min(f.size(), kMaxTaxels); ++i) {
      if (std::isfinite(f.values[static_cast<std::size_t>(i)])) {
        peak = std::max(peak, static_cast<double>(f.values[static_cast<std::size_t>(i)]));
      }
    }
  }
  void Draw(ViewContext& context, const Message<TactileFrame>& m) override {
    Offer(context, image_, raw_, [&](std::int64_t utc_ns, foxglove::RawImage* out) {
      view::TactileImageOptions options;
      const double peak = context.peak_of_sensor[m.payload.sensor_id];
      options.full_scale =
          params().tactile_full_scale > 0 ? params().tactile_full_scale : std::max(peak, 1e-9);
      options.upscale = static_cast<int>(params().tactile_upscale);
      return view::TactileFrameToRawImage(m.payload, utc_ns, TactileFrameId(m.payload.sensor_id),
                                          options, out);
    });
  }
  ViewChannel& image_;
  foxglove::RawImage raw_;
};

class ContactSetStream final : public VisualStream<ContactSet, v1::ContactSet> {
 public:
  ContactSetStream(Stage& owner, const std::string& stream, const std::string& topic,
                   const ViewParams& params)
      : VisualStream(owner, stream, topic, params),
        annotations_(AddChannel("/annotations", *foxglove::ImageAnnotations::descriptor(), true)) {}

 private:
  void Draw(ViewContext& context, const Message<ContactSet>& m) override {
    Offer(context, annotations_, out_, [&](std::int64_t utc_ns, foxglove::ImageAnnotations* out) {
      auto pitch = context.pitch_m_of_sensor.find(m.payload.sensor_id);
      if (pitch == context.pitch_m_of_sensor.end()) return false;  // its array is not shown
      view::ContactAnnotationOptions options;
      options.pitch_m = pitch->second;
      options.upscale = static_cast<int>(params().tactile_upscale);
      return view::ContactSetToImageAnnotations(m.payload, utc_ns, options, out);
    });
  }
  ViewChannel& annotations_;
  foxglove::ImageAnnotations out_;
};

class MarkerPoseStream final : public VisualStream<MarkerPose, v1::MarkerPose> {
 public:
  MarkerPoseStream(Stage& owner, const std::string& stream, const std::string& topic,
                   const ViewParams& params)
      : VisualStream(owner, stream, topic, params),
        annotations_(AddChannel("/annotations", *foxglove::ImageAnnotations::descriptor(), true)),
        tf_(AddChannel("/tf", *foxglove::FrameTransforms::descriptor(), false)) {}

 private:
  void Draw(ViewContext& context, const Message<MarkerPose>& m) override {
    Offer(context, annotations_, annotations_out_,
          [&](std::int64_t utc_ns, foxglove::ImageAnnotations* out) {
            return view::MarkerPoseToImageAnnotations(m.payload, utc_ns, out);
          });
    if (m.payload.marker_count == 0 && !m.payload.valid) return;
    Offer(context, tf_, tf_out_, [&](std::int64_t utc_ns, foxglove::FrameTransforms* out) {
      return view::MarkerPoseToFrameTransforms(m.payload, utc_ns,
                                               CameraFrameId(m.payload.camera_id), out);
    });
  }
  ViewChannel& annotations_;
  ViewChannel& tf_;
  foxglove::ImageAnnotations annotations_out_;
  foxglove::FrameTransforms tf_out_;
};

class TrackedPatchesStream final : public VisualStream<TrackedPatches, v1::TrackedPatches> {
 public:
  TrackedPatchesStream(Stage& owner, const std::string& stream, const std::string& topic,
                       const ViewParams& params)
      : VisualStream(owner, stream, topic, params),
        annotations_(AddChannel("/annotations", *foxglove::ImageAnnotations::descriptor(), true)) {}

 private:
  void Draw(ViewContext& context, const Message<TrackedPatches>& m) override {
    Offer(context, annotations_, out_, [&](std::int64_t utc_ns, foxglove::ImageAnnotations* out) {
      return view::TrackedPatchesToImageAnnotations(m.payload, utc_ns, {}, out);
    });
  }
  ViewChannel& annotations_;
  foxglove::ImageAnnotations out_;
};

template <Payload T, class Proto, auto kConvert>
class PoseStream final : public VisualStream<T, Proto> {
 public:
  PoseStream(Stage& owner, const std::string& stream, const std::string& topic,
             const ViewParams& params)
      : VisualStream<T, Proto>(owner, stream, topic, params),
        tf_(this->AddChannel("/tf", *foxglove::FrameTransforms::descriptor(), false)) {}

 private:
  void Draw(ViewContext& context, const Message<T>& m) override {
    this->Offer(context, tf_, out_, [&](std::int64_t utc_ns, foxglove::FrameTransforms* out) {
      return kConvert(m.payload, utc_ns, out, nullptr);
    });
  }
  ViewChannel& tf_;
  foxglove::FrameTransforms out_;
};

class CameraFrameStream final : public VisualStream<CameraFrame, void> {
 public:
  CameraFrameStream(Stage& owner, const std::string& stream, const std::string& topic,
                    const ViewParams& params)
      : VisualStream(owner, stream, topic, params),
        image_(AddChannel("/image", *foxglove::CompressedImage::descriptor(), true)) {}

 private:
  void Draw(ViewContext& context, const Message<CameraFrame>& m) override {
    Offer(context, image_, out_, [&](std::int64_t utc_ns, foxglove::CompressedImage* out) {
      return view::CameraFrameToCompressedImage(m.payload, utc_ns,
                                                CameraFrameId(m.payload.camera_id), out, nullptr,
                                                static_cast<int>(params().jpeg_quality));
    });
  }
  ViewChannel& image_;
  foxglove::CompressedImage out_;
};

class GreyImageStream final : public VisualStream<GreyImage, void> {
 public:
  GreyImageStream(Stage& owner, const std::string& stream, const std::string& topic,
                  const ViewParams& params)
      : VisualStream(owner, stream, topic, params),
        image_(AddChannel("/image", *foxglove::RawImage::descriptor(), true)) {}

 private:
  void Draw(ViewContext& context, const Message<GreyImage>& m) override {
    Offer(context, image_, out_, [&](std::int64_t utc_ns, foxglove::RawImage* out) {
      return view::GreyImageToRawImage(m.payload, utc_ns, CameraFrameId(m.payload.camera_id), out);
    });
  }
  ViewChannel& image_;
  foxglove::RawImage out_;
};

bool SensorPoseTf(const SensorPose& p, std::int64_t t, foxglove::FrameTransforms* out,
                  std::string* why) {
  return view::SensorPoseToFrameTransforms(p, t, out, why);
}
bool FramePoseTf(const FramePose& p, std::int64_t t, foxglove::FrameTransforms* out,
                 std::string* why) {
  return view::FramePoseToFrameTransforms(p, t, out, why);
}

template <class S>
std::unique_ptr<ViewStream> Make(Stage& owner, const std::string& stream, const std::string& topic,
                                 const ViewParams& params) {
  return std::make_unique<S>(owner, stream, topic, params);
}

using Maker = std::unique_ptr<ViewStream> (*)(Stage&, const std::string&, const std::string&,
                                              const ViewParams&);
struct VisualKind {
  std::string_view type;
  Maker make;
  bool wire;  // the type also has a wire type
};

constexpr VisualKind kVisualKinds[] = {
    {TactileFrame::kTypeName, Make<TactileFrameStream>, true},
    {ContactSet::kTypeName, Make<ContactSetStream>, true},
    {MarkerPose::kTypeName, Make<MarkerPoseStream>, true},
    {TrackedPatches::kTypeName, Make<TrackedPatchesStream>, true},
    {SensorPose::kTypeName, Make<PoseStream<SensorPose, v1::SensorPose, SensorPoseTf>>, true},
    {FramePose::kTypeName, Make<PoseStream<FramePose, v1::FramePose, FramePoseTf>>, true},
    {CameraFrame::kTypeName, Make<CameraFrameStream>, false},
    {GreyImage::kTypeName, Make<GreyImageStream>, false},
};

}  // namespace

bool IsVisualType(std::string_view type) {
  return std::any_of(std::begin(kVisualKinds), std::end(kVisualKinds),
                     [&](const VisualKind& k) { return k.type == type; });
}

std::string VisualOnlyTypeNames() {
  std::string names;
  for (const VisualKind& k : kVisualKinds) {
    if (k.wire) continue;
    if (!names.empty()) names += ", ";
    names += k.type;
  }
  return names;
}

std::unique_ptr<ViewStream> MakeVisualStream(Stage& owner, const std::string& stream,
                                             const std::string& type, const std::string& topic,
                                             const ViewParams& params) {
  for (const VisualKind& k : kVisualKinds) {
    if (k.type == type) return k.make(owner, stream, topic, params);
  }
  return nullptr;
}

}  // namespace vtp::view_internal
