#include "wire/wire_type.h"

#include <gtest/gtest.h>

#include <google/protobuf/descriptor.h>

#include <cmath>
#include <memory>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "pipeline/clock.h"
#include "schemas/camera_truth_convert.h"
#include "schemas/fusion_convert.h"
#include "schemas/fusion_payloads_convert.h"
#include "schemas/grasp_convert.h"
#include "schemas/optical_convert.h"
#include "schemas/plant_convert.h"
#include "schemas/servo_convert.h"
#include "schemas/tactile_convert.h"
#include "schemas/vision_convert.h"

namespace vtp::io {
namespace {

// A stage that only owns ports (the test drives them).
struct Holder final : Stage {
  std::string_view kind() const override { return "Holder"; }
  void Process() override {}
};

TactileFrame Sample(TactileFrame*) {
  TactileFrame f;
  f.sensor_id = 2;
  f.rows = 4;
  f.cols = 6;
  f.pitch_m = 0.004;
  f.unit = TactileUnit::kPressurePa;
  for (int i = 0; i < f.size(); ++i) f.values[static_cast<std::size_t>(i)] = 3.25f * i;
  f.values[7] = std::nanf("");
  return f;
}
ContactSet Sample(ContactSet*) {
  ContactSet s;
  s.sensor_id = 1;
  s.count = 3;
  for (int i = 0; i < 3; ++i) {
    s.contacts[static_cast<std::size_t>(i)].id = i + 4;
    s.contacts[static_cast<std::size_t>(i)].force_n = 0.5 * i;
    s.contacts[static_cast<std::size_t>(i)].x_m = -0.001 * i;
  }
  return s;
}
ContactTruth Sample(ContactTruth*) {
  ContactTruth t;
  t.count = 1;
  t.contacts[0].force_n = 2.5;
  t.contacts[0].slipping = true;
  return t;
}
TactileEvent Sample(TactileEvent*) {
  return {3, TactileEvent::Kind::kSlipStarted, 4, kFlagTouch | kFlagSlip, 1.75};
}
MarkerPose Sample(MarkerPose*) {
  MarkerPose m;
  m.object.assign("tube");
  m.valid = true;
  m.X_CO.translation_m = Eigen::Vector3d(0.1, 0.2, 0.9);
  m.X_CO.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  m.marker_count = 1;
  m.markers[0].id = 7;
  for (int k = 0; k < 4; ++k) m.markers[0].corners_px[k] = Eigen::Vector2f(k, 2.f * k);
  return m;
}
TrackedPatches Sample(TrackedPatches*) {
  TrackedPatches t;
  t.count = 1;
  t.patches[0].name.assign("corner");
  t.patches[0].warp = WarpKind::kAffine;
  t.patches[0].parameters = {1, 2, 3, 4, 5, 6, 0, 0};
  t.patches[0].center_px = Eigen::Vector2d(100.5, 80.25);
  t.patches[0].converged = true;
  return t;
}
Twist Sample(Twist*) {
  Twist t;
  t.body.assign("tool");
  t.base.assign("world");
  t.expressed_in.assign("world");
  t.linear_m_s = Eigen::Vector3d(0.01, 0, -0.02);
  t.angular_rad_s = Eigen::Vector3d(0, 0.5, 0);
  return t;
}
FusionState Sample(FusionState*) {
  FusionState s;
  s.phase = FusionPhase::kMaintain;
  s.phase_entered_ns = 5'000'000;
  s.p_tact_diagonal = {0, 0, 1, 0, 0, 0};
  s.p_vis_diagonal = {1, 1, 0, 1, 1, 1};
  s.visual_error_norm = 3;
  return s;
}
PointCloud Sample(PointCloud*) {
  PointCloud c;
  c.frame.assign("object");
  c.count = 5;
  for (int i = 0; i < 5; ++i)
    c.points_m[static_cast<std::size_t>(i)] = Eigen::Vector3f(i, -i, 0.5f);
  c.primitive = PointCloud::Primitive::kPlane;
  c.primitive_parameters = {0, 0, 1, 0.5, 0, 0, 0};
  return c;
}

GripperCommand Sample(GripperCommand*) {
  GripperCommand c;
  c.phase = FusionPhase::kGraspForce;
  c.v_gripper_m_s = -0.002;
  c.finger_force_n = {1.0, 1.25};
  c.desired_force_n = 1.5;
  return c;
}
PhaseEvent Sample(PhaseEvent*) {
  PhaseEvent e;
  e.from = FusionPhase::kApproach;
  e.to = FusionPhase::kMakeContact;
  e.reason.assign("visual servo converged");
  e.time_ns = 2'000'000'000;
  return e;
}
Pose3 SamplePose() {
  Pose3 p;
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.25, Eigen::Vector3d::UnitX()));
  p.translation_m = Eigen::Vector3d(0.01, 0.02, 0.3);
  return p;
}
SensorPose Sample(SensorPose*) {
  SensorPose s;
  s.sensor_id = 1;
  s.frame.assign("left_sensor");
  s.base.assign("world");
  s.X_WS = SamplePose();
  return s;
}
FramePose Sample(FramePose*) {
  FramePose f;
  f.base.assign("world");
  f.body.assign("tool");
  f.rotation = SamplePose().rotation;
  f.translation_m = Eigen::Vector3d(0, 0, 0.2);
  return f;
}
TactileServoStatus Sample(TactileServoStatus*) {
  TactileServoStatus s;
  s.in_contact = true;
  s.contact_id = 2;
  s.error = Eigen::Vector4d(0.001, -0.002, 0.1, 0.05);
  s.command = Eigen::Vector4d(0.01, 0.02, 0.003, -0.1);
  s.error_norm = s.error.norm();
  return s;
}
ServoStatus Sample(ServoStatus*) {
  ServoStatus s;
  s.valid = true;
  s.error_px = {Eigen::Vector2d(3, -4), Eigen::Vector2d(-1, 2)};
  s.error_norm_px = std::sqrt(30.0);
  s.depth_m = {0.8, 0.85};
  s.robot_W_m = Eigen::Vector3d(0.05, 0, 0.8);
  return s;
}
ServoEvent Sample(ServoEvent*) { return {ServoEvent::Kind::kResumed, 4.5, 0.002}; }
PlantCommand Sample(PlantCommand*) { return {-0.003}; }
PlantTruth Sample(PlantTruth*) {
  PlantTruth t;
  t.time_s = 1.25;
  t.X_WO = SamplePose();
  t.opening_m = 0.04;
  t.object_state = PlantObjectState::kHeld;
  t.contacts[1].in_contact = true;
  t.contacts[1].normal_force_n = 1.5;
  t.contacts[1].force_W = Eigen::Vector3d(-1.5, 0, 0.1);
  t.ft_force_n = Eigen::Vector3d(0, 0, -0.2);
  return t;
}
CameraTruth Sample(CameraTruth*) {
  CameraTruth t;
  t.camera_id = 1;
  t.index = 9;
  t.X_CO = SamplePose();
  t.marker_count = 1;
  t.markers[0].id = 3;
  t.markers[0].corners_px.fill(Eigen::Vector2d(10, 20));
  t.patch_count = 1;
  t.patches[0].name.assign("corner");
  t.patches[0].center_px = Eigen::Vector2d(5, 6);
  t.patches[0].corners_px.fill(Eigen::Vector2d(1, 2));
  return t;
}
OpticalForces Sample(OpticalForces*) {
  OpticalForces f;
  f.count = 2;
  f.flags = kFlagTouch;
  f.max_force_element = 1;
  f.elements[1].force_n = Eigen::Vector3d(0.1, 0, 1.2);
  f.elements[1].flags = kFlagTouch;
  f.total_normal_n = 1.2;
  return f;
}
OpticalTruth Sample(OpticalTruth*) {
  OpticalTruth t;
  t.phase = OpticalTruth::Phase::kShear;
  t.count = 1;
  t.max_force_element = 0;
  t.elements[0] = {1.5, 0.2, 0, 30, 40, 5, false};
  return t;
}

// Payload equality through the converters (which are tested field by field).
template <class Proto, class T>
std::string Canonical(const T& payload) {
  Proto proto;
  ToProto(payload, &proto);
  return proto.SerializeAsString();
}

// Producer → [wire input] → bytes → [wire output] → collector, all through real edges.
template <class T>
class WireLoop {
 public:
  explicit WireLoop(const WireType& type) : type_(type) {
    for (Holder* h : {&producer_, &reader_, &writer_, &collector_}) h->set_clock(&clock_);
    producer_.set_name("producer");
    reader_.set_name("reader");
    writer_.set_name("writer");
    collector_.set_name("collector");
    wire_in_ = type.MakeInput(reader_, "in");
    wire_out_ = type.MakeOutput(writer_, "out");
    edges_.push_back(ConnectPorts(out_, *wire_in_, 16, Overflow::kBlock));
    edges_.push_back(ConnectPorts(*wire_out_, in_, 16, Overflow::kBlock));
  }
  void SetTimeNs(std::int64_t t) { clock_.Set(t); }
  void Emit(const T& payload, std::int64_t origin_ns) { out_.Emit(payload, origin_ns); }
  bool ReadSerialized(std::string& bytes, WireEnvelope& env, std::int64_t utc_offset_ns = 0) {
    return type_.ReadSerialized(*wire_in_, "producer.out", "left_sensor", bytes, env,
                                utc_offset_ns);
  }
  bool Discard() { return type_.Discard(*wire_in_); }
  bool EmitParsed(std::string_view bytes, WireEnvelope& env, std::int64_t utc_offset_ns = 0) {
    return type_.EmitParsed(*wire_out_, bytes, env, utc_offset_ns);
  }
  bool Receive(Message<T>& m) { return in_.Read(m); }

 private:
  const WireType& type_;
  SimulatedClock clock_;
  Holder producer_, reader_, writer_, collector_;
  OutputPort<T> out_{producer_, "out"};
  InputPort<T> in_{collector_, "in"};
  std::unique_ptr<InputPortBase> wire_in_;
  std::unique_ptr<OutputPortBase> wire_out_;
  std::vector<std::unique_ptr<EdgeBase>> edges_;
};

template <class T>
class WireTypeRoundTrip : public ::testing::Test {};

template <class T, class P>
struct Pair {
  using Payload = T;
  using Proto = P;
};
using AllPairs = ::testing::Types<
    Pair<TactileFrame, v1::TactileFrame>, Pair<ContactSet, v1::ContactSet>,
    Pair<ContactTruth, v1::ContactTruth>, Pair<TactileEvent, v1::TactileEvent>,
    Pair<MarkerPose, v1::MarkerPose>, Pair<TrackedPatches, v1::TrackedPatches>,
    Pair<Twist, v1::Twist>, Pair<FusionState, v1::FusionState>, Pair<PointCloud, v1::PointCloud>,
    Pair<GripperCommand, v1::GripperCommand>, Pair<PhaseEvent, v1::PhaseEvent>,
    Pair<SensorPose, v1::SensorPose>, Pair<FramePose, v1::FramePose>,
    Pair<TactileServoStatus, v1::TactileServoStatus>, Pair<ServoStatus, v1::ServoStatus>,
    Pair<ServoEvent, v1::ServoEvent>, Pair<PlantCommand, v1::PlantCommand>,
    Pair<PlantTruth, v1::PlantTruth>, Pair<CameraTruth, v1::CameraTruth>,
    Pair<OpticalForces, v1::OpticalForces>, Pair<OpticalTruth, v1::OpticalTruth>>;
TYPED_TEST_SUITE(WireTypeRoundTrip, AllPairs);

TYPED_TEST(WireTypeRoundTrip, ThroughPortsBytesAndBack) {
  using T = typename TypeParam::Payload;
  using Proto = typename TypeParam::Proto;
  const WireType* type = FindWireType(T::kTypeName);
  ASSERT_NE(type, nullptr) << T::kTypeName;
  EXPECT_EQ(type->type_name(), T::kTypeName);
  EXPECT_EQ(&type->descriptor(), Proto::descriptor());
  EXPECT_EQ(type->dds_type_name(), "vtp::" + std::string(T::kTypeName));

  WireLoop<T> loop(*type);
  const T payload = Sample(static_cast<T*>(nullptr));
  std::string bytes = "stale content";
  WireEnvelope env;
  EXPECT_FALSE(loop.ReadSerialized(bytes, env));  // nothing waits
  loop.SetTimeNs(1000);
  loop.Emit(payload, 777);
  ASSERT_TRUE(loop.ReadSerialized(bytes, env));
  EXPECT_EQ(env.seq, 0u);
  EXPECT_EQ(env.stamp_ns, 1000);
  EXPECT_EQ(env.origin_ns, 777);

  Proto proto;
  ASSERT_TRUE(proto.ParseFromString(bytes));
  EXPECT_EQ(proto.header().seq(), 0u);
  EXPECT_EQ(proto.header().stamp_ns(), 1000);
  EXPECT_EQ(proto.header().origin_ns(), 777);
  EXPECT_EQ(proto.header().frame_id(), "left_sensor");
  EXPECT_EQ(proto.header().source(), "producer.out");
  std::string why;
  EXPECT_TRUE(type->Validate(bytes, &why)) << why;

  loop.SetTimeNs(5000);
  WireEnvelope parsed_env;
  ASSERT_TRUE(loop.EmitParsed(bytes, parsed_env));
  EXPECT_EQ(parsed_env.seq, 0u);
  EXPECT_EQ(parsed_env.stamp_ns, 1000);
  EXPECT_EQ(parsed_env.origin_ns, 777);
  Message<T> received;
  ASSERT_TRUE(loop.Receive(received));
  EXPECT_EQ(received.origin_ns, 777);  // the recorded origin, not the replay time
  EXPECT_EQ(received.stamp_ns, 5000);
  EXPECT_EQ((Canonical<Proto>(received.payload)), (Canonical<Proto>(payload)));
  EXPECT_FALSE(loop.Receive(received));
}

// Graph time leaves as UTC: the bytes' header (and the times FusionState and PhaseEvent
// carry) are graph time + the offset, and a reader on a clock with the same offset gets
// the graph times back exactly.
TYPED_TEST(WireTypeRoundTrip, TimesLeaveShiftedByTheUtcOffsetAndComeBackExactly) {
  using T = typename TypeParam::Payload;
  using Proto = typename TypeParam::Proto;
  const WireType* type = FindWireType(T::kTypeName);
  ASSERT_NE(type, nullptr);
  constexpr std::int64_t kOffset = 1'766'500'000'123'456'789;  // 2025-12, as a real run has
  WireLoop<T> loop(*type);
  const T payload = Sample(static_cast<T*>(nullptr));
  loop.SetTimeNs(2'000'000);
  loop.Emit(payload, 1'500'000);
  std::string bytes;
  WireEnvelope env;
  ASSERT_TRUE(loop.ReadSerialized(bytes, env, kOffset));
  EXPECT_EQ(env.stamp_ns, kOffset + 2'000'000);
  EXPECT_EQ(env.origin_ns, kOffset + 1'500'000);
  Proto proto;
  ASSERT_TRUE(proto.ParseFromString(bytes));
  EXPECT_EQ(proto.header().stamp_ns(), kOffset + 2'000'000);
  EXPECT_EQ(proto.header().origin_ns(), kOffset + 1'500'000);
  Proto unshifted;
  ToProto(payload, &unshifted);
  if constexpr (std::is_same_v<Proto, v1::FusionState>) {
    EXPECT_EQ(proto.phase_entered_ns(), unshifted.phase_entered_ns() + kOffset);
  } else if constexpr (std::is_same_v<Proto, v1::PhaseEvent>) {
    EXPECT_EQ(proto.time_ns(), unshifted.time_ns() + kOffset);
  }

  WireEnvelope parsed_env;
  ASSERT_TRUE(loop.EmitParsed(bytes, parsed_env, kOffset));
  EXPECT_EQ(parsed_env.origin_ns, kOffset + 1'500'000);  // the header as read
  Message<T> received;
  ASSERT_TRUE(loop.Receive(received));
  EXPECT_EQ(received.origin_ns, 1'500'000);
  EXPECT_EQ((Canonical<Proto>(received.payload)), (Canonical<Proto>(payload)));
}

TYPED_TEST(WireTypeRoundTrip, GarbageAndTruncatedBytesEmitNothing) {
  using T = typename TypeParam::Payload;
  const WireType& type = *FindWireType(T::kTypeName);
  WireLoop<T> loop(type);
  loop.Emit(Sample(static_cast<T*>(nullptr)), 1);
  std::string bytes;
  WireEnvelope env;
  ASSERT_TRUE(loop.ReadSerialized(bytes, env));
  ASSERT_GT(bytes.size(), 2u);
  std::string why;
  for (const std::string& bad : {std::string("\xff\xff\xff\xff", 4), std::string("\x0a\x7f", 2),
                                 bytes.substr(0, bytes.size() - 1)}) {
    EXPECT_FALSE(loop.EmitParsed(bad, env));
    EXPECT_FALSE(type.Validate(bad, &why));
    EXPECT_NE(why.find("not a valid vtp.v1." + std::string(T::kTypeName)), std::string::npos)
        << why;
  }
  Message<T> received;
  EXPECT_FALSE(loop.Receive(received));
}

TEST(WireType, DiscardDropsTheOldest) {
  WireLoop<Twist> loop(*FindWireType("Twist"));
  Twist a, b;
  a.body.assign("a");
  b.body.assign("b");
  loop.Emit(a, 1);
  loop.Emit(b, 2);
  EXPECT_TRUE(loop.Discard());
  std::string bytes;
  WireEnvelope env;
  ASSERT_TRUE(loop.ReadSerialized(bytes, env));
  EXPECT_EQ(env.seq, 1u);
  v1::Twist proto;
  ASSERT_TRUE(proto.ParseFromString(bytes));
  EXPECT_EQ(proto.body(), "b");
  EXPECT_FALSE(loop.Discard());
}

TEST(WireType, ValidBytesBeyondTheInProcessLimitsAreRejected) {
  const WireType& type = *FindWireType("ContactSet");
  v1::ContactSet proto;
  for (int i = 0; i < ContactSet::kMaxContacts + 1; ++i) proto.add_contacts()->set_id(i);
  const std::string bytes = proto.SerializeAsString();
  std::string why;
  EXPECT_FALSE(type.Validate(bytes, &why));
  EXPECT_EQ(why, "ContactSet.contacts: 9 entries, at most 8");
  WireLoop<ContactSet> loop(type);
  WireEnvelope env;
  EXPECT_FALSE(loop.EmitParsed(bytes, env));
  Message<ContactSet> received;
  EXPECT_FALSE(loop.Receive(received));

  v1::TactileFrame frame;
  frame.set_rows(64);
  frame.set_cols(64);
  frame.mutable_values()->Resize(64 * 64, 1.f);
  EXPECT_FALSE(FindWireType("TactileFrame")->Validate(frame.SerializeAsString(), &why));
  EXPECT_NE(why.find("4096 taxels, at most 1024"), std::string::npos) << why;
}

TEST(WireType, LookupByEveryName) {
  const std::vector<std::string> names = {
      "TactileFrame",   "ContactSet",   "ContactTruth", "TactileEvent",       "MarkerPose",
      "TrackedPatches", "Twist",        "FusionState",  "PointCloud",         "GripperCommand",
      "PhaseEvent",     "SensorPose",   "FramePose",    "TactileServoStatus", "ServoStatus",
      "ServoEvent",     "PlantCommand", "PlantTruth",   "CameraTruth",        "OpticalForces",
      "OpticalTruth"};
  ASSERT_EQ(AllWireTypes().size(), names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    const WireType* type = FindWireType(names[i]);
    ASSERT_NE(type, nullptr) << names[i];
    EXPECT_EQ(AllWireTypes()[i], type);  // fixed order
    EXPECT_EQ(FindWireTypeByWireName("vtp.v1." + names[i]), type);
    EXPECT_EQ(FindWireTypeByWireName("vtp::" + names[i]), type);
    EXPECT_EQ(type->descriptor().full_name(), "vtp.v1." + names[i]);
    EXPECT_NE(WireTypeNames().find(names[i]), std::string::npos);
  }
  EXPECT_EQ(WireTypeNames().substr(0, 26), "TactileFrame, ContactSet, ");
  EXPECT_EQ(FindWireType("vtp::Twist"), nullptr);
  EXPECT_EQ(FindWireType("Stats"), nullptr);
  EXPECT_EQ(FindWireTypeByWireName("Twist"), nullptr);
  EXPECT_EQ(FindWireTypeByWireName("vtp.v2.Twist"), nullptr);
  EXPECT_EQ(FindWireTypeByWireName("vtp::v1::Twist"), nullptr);
}

TEST(WireType, EveryMessageStartsWithItsHeader) {
  for (const WireType* type : AllWireTypes()) {
    const google::protobuf::FieldDescriptor* first = type->descriptor().FindFieldByNumber(1);
    ASSERT_NE(first, nullptr) << type->type_name();
    EXPECT_EQ(first->name(), "header") << type->type_name();
    ASSERT_NE(first->message_type(), nullptr) << type->type_name();
    EXPECT_EQ(first->message_type()->full_name(), "vtp.v1.Header") << type->type_name();
  }
}

TEST(WireType, PortsMadeByTheTypeCarryItsName) {
  const WireType& type = *FindWireType("MarkerPose");
  Holder owner;
  auto in = type.MakeInput(owner, "poses", InputMode::kLatest);
  auto out = type.MakeOutput(owner, "republished");
  EXPECT_EQ(in->type_name(), "MarkerPose");
  EXPECT_EQ(in->mode(), InputMode::kLatest);
  EXPECT_EQ(in->name(), "poses");
  EXPECT_EQ(out->type_name(), "MarkerPose");
  EXPECT_EQ(owner.inputs().size(), 1u);
  EXPECT_EQ(owner.outputs().size(), 1u);
}

TEST(WireType, SharedTypeIsSafeFromManyThreads) {
  // Wire types are singletons; their scratch state is per thread (run under TSan too).
  const WireType& type = *FindWireType("ContactSet");
  constexpr int kMessages = 2000;
  auto worker = [&type](int sensor, int* good) {
    WireLoop<ContactSet> loop(type);
    ContactSet payload = Sample(static_cast<ContactSet*>(nullptr));
    payload.sensor_id = static_cast<std::uint32_t>(sensor);
    std::string bytes;
    WireEnvelope env;
    Message<ContactSet> m;
    for (int i = 0; i < kMessages; ++i) {
      payload.contacts[0].force_n = i;
      loop.Emit(payload, i);
      if (!loop.ReadSerialized(bytes, env) || !loop.EmitParsed(bytes, env) || !loop.Receive(m)) {
        continue;
      }
      if (m.payload.sensor_id == payload.sensor_id && m.payload.contacts[0].force_n == i &&
          m.origin_ns == i) {
        ++*good;
      }
    }
  };
  int good_a = 0, good_b = 0;
  std::thread a(worker, 1, &good_a);
  std::thread b(worker, 2, &good_b);
  a.join();
  b.join();
  EXPECT_EQ(good_a, kMessages);
  EXPECT_EQ(good_b, kMessages);
}

}  // namespace
}  // namespace vtp::io
