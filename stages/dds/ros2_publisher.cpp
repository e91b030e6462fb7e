#include "stages/dds/ros2_publisher.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <typeinfo>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dds/ros2/geometry_msgs.h"
#include "dds/ros2/geometry_msgs_cdr.h"
#include "dds/ros2/ros2_writer.h"
#include "pipeline/config_error.h"
#include "stages/dds/ros2_mapping.h"
#include "stages/fusion/fusion_types.h"
#include "stages/tactile/tactile_frame.h"
#include "stages/vision/vision_types.h"

namespace vtp::io {
namespace {

namespace r2 = dds::ros2;

// Converts a T read from an InputPort<T> into Ros2 message M and writes it.
template <Payload T, class M>
class TypedRos2Publisher final : public Ros2Publisher {
 public:
  TypedRos2Publisher(dds::Participant& participant, std::string_view topic,
                     const dds::QosProfile& qos, std::string_view frame_id)
      : writer_(participant, topic, qos), frame_id_(frame_id) {}

  bool PublishNext(InputPortBase& input, std::int64_t utc_offset_ns) override {
    if (input.type() != typeid(T)) {
      throw std::invalid_argument("Ros2Publisher for " + std::string(T::kTypeName) +
                                  " was given port '" + input.owner().name() + "." + input.name() +
                                  "' of type " + std::string(input.type_name()));
    }
    if (!static_cast<InputPort<T>&>(input).Read(message_)) return false;
    const std::int64_t stamp_ns = message_.stamp_ns + utc_offset_ns;
    if (ToRos2(message_.payload, stamp_ns, frame_id_, sample_)) writer_.Write(sample_);
    return true;
  }

  std::string_view ros2_type_name() const override { return M::kRos2TypeName; }

 private:
  r2::Ros2Writer<M> writer_;
  std::string frame_id_;
  Message<T> message_;
  M sample_;
};

}  // namespace

std::unique_ptr<Ros2Publisher> MakeRos2Publisher(std::string_view type_name,
                                                 dds::Participant& participant,
                                                 std::string_view topic, const dds::QosProfile& qos,
                                                 std::string_view frame_id) {
  Require(frame_id.size() <= r2::kMaxFrameIdBytes, "frame_id", frame_id,
          "longer than " + std::to_string(r2::kMaxFrameIdBytes) + " bytes");
  if (type_name == Twist::kTypeName) {
    return std::make_unique<TypedRos2Publisher<Twist, r2::TwistStamped>>(participant, topic, qos,
                                                                         frame_id);
  }
  if (type_name == MarkerPose::kTypeName) {
    return std::make_unique<TypedRos2Publisher<MarkerPose, r2::PoseStamped>>(participant, topic,
                                                                             qos, frame_id);
  }
  if (type_name == ContactSet::kTypeName) {
    return std::make_unique<TypedRos2Publisher<ContactSet, r2::WrenchStamped>>(participant, topic,
                                                                               qos, frame_id);
  }
  return nullptr;
}

std::string Ros2MappableTypes() { return "ContactSet, MarkerPose, Twist"; }

}  // namespace vtp::io
