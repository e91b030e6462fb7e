#pragma once
/// @file
/// Test rig for the DDS stages, generic over every wire type: a feeder stage that emits
/// protobuf bytes into the graph (WireType::EmitParsed), a collector that reads them
/// back out (ReadSerialized), and a sample message per type filled through protobuf
/// reflection, so that a test covers every registered schema without naming its C++
/// struct.

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/message_differencer.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "pipeline/clock.h"
#include "pipeline/stage.h"
#include "wire/wire_type.h"

namespace vtp::io::testing {

/// Emits protobuf bytes of one wire type on its output `out`.
class WireFeeder final : public Stage {
 public:
  explicit WireFeeder(const WireType& wire) : wire_(wire), out_(wire.MakeOutput(*this, "out")) {}
  std::string_view kind() const override { return "WireFeeder"; }
  void Process() override {}
  OutputPortBase& out() { return *out_; }
  bool Emit(const std::string& bytes) {
    WireEnvelope envelope;
    return wire_.EmitParsed(*out_, bytes, envelope);
  }

 private:
  const WireType& wire_;
  std::unique_ptr<OutputPortBase> out_;
};

/// Reads what arrives on its input `in` back into protobuf bytes.
class WireCollector final : public Stage {
 public:
  explicit WireCollector(const WireType& wire) : wire_(wire), in_(wire.MakeInput(*this, "in")) {}
  std::string_view kind() const override { return "WireCollector"; }
  void Process() override {}
  InputPortBase& in() { return *in_; }
  /// Moves every waiting message into received().
  void Collect() {
    std::string bytes;
    WireEnvelope envelope;
    while (wire_.ReadSerialized(*in_, "collector.in", "", bytes, envelope)) {
      received_.push_back(bytes);
      envelopes_.push_back(envelope);
    }
  }
  const std::vector<std::string>& received() const { return received_; }
  const std::vector<WireEnvelope>& envelopes() const { return envelopes_; }

 private:
  const WireType& wire_;
  std::unique_ptr<InputPortBase> in_;
  std::vector<std::string> received_;
  std::vector<WireEnvelope> envelopes_;
};

/// A fresh message of the wire type's protobuf (generated class).
inline std::unique_ptr<google::protobuf::Message> NewMessage(const WireType& wire) {
  const google::protobuf::Message* prototype =
      google::protobuf::MessageFactory::generated_factory()->GetPrototype(&wire.descriptor());
  return std::unique_ptr<google::protobuf::Message>(prototype->New());
}

/// Sets every singular scalar field of `m` (not the header) to a value derived from
/// `i`; with `nested`, fills singular sub-messages the same way.
inline void FillScalars(google::protobuf::Message& m, int i, bool nested) {
  using google::protobuf::FieldDescriptor;
  const google::protobuf::Descriptor* d = m.GetDescriptor();
  const google::protobuf::Reflection* r = m.GetReflection();
  for (int k = 0; k < d->field_count(); ++k) {
    const FieldDescriptor* f = d->field(k);
    if (f->is_repeated() || f->name() == "header") continue;
    const int v = i + k + 1;
    switch (f->cpp_type()) {
      case FieldDescriptor::CPPTYPE_INT32:
        r->SetInt32(&m, f, v);
        break;
      case FieldDescriptor::CPPTYPE_INT64:
        r->SetInt64(&m, f, v);
        break;
      case FieldDescriptor::CPPTYPE_UINT32:
        r->SetUInt32(&m, f, static_cast<std::uint32_t>(v));
        break;
      case FieldDescriptor::CPPTYPE_UINT64:
        r->SetUInt64(&m, f, static_cast<std::uint64_t>(v));
        break;
      case FieldDescriptor::CPPTYPE_DOUBLE:
        r->SetDouble(&m, f, 0.125 * v);
        break;
      case FieldDescriptor::CPPTYPE_FLOAT:
        r->SetFloat(&m, f, 0.25f * static_cast<float>(v));
        break;
      case FieldDescriptor::CPPTYPE_BOOL:
        r->SetBool(&m, f, true);
        break;
      case FieldDescriptor::CPPTYPE_ENUM: {
        const auto* e = f->enum_type();
        r->SetEnum(&m, f, e->value(e->value_count() > 1 ? 1 : 0));
        break;
      }
      case FieldDescriptor::CPPTYPE_STRING:
        r->SetString(&m, f, "s" + std::to_string(v));
        break;
      case FieldDescriptor::CPPTYPE_MESSAGE:
        if (nested) FillScalars(*r->MutableMessage(&m, f), i, nested);
        break;
    }
  }
}

/// Protobuf text of a sample for the types that need one, else "".
inline std::string ExplicitSampleText(std::string_view type_name) {
  static const std::map<std::string_view, std::string> kText = {
      {"TactileFrame",
       "sensor_id: 3 rows: 2 cols: 3 pitch_m: 0.005 unit: TACTILE_UNIT_PRESSURE_PA "
       "values: [1, 2.5, 3, 4, 5, 6.25]"},
      {"ContactSet",
       "sensor_id: 2 contacts { id: 1 x_m: 0.01 y_m: -0.02 force_n: 0.75 taxels: 9 "
       "velocity_x_m_s: 0.002 } contacts { id: 4 force_n: 1.5 eccentricity: 0.3 area_m2: 1e-5 }"},
      {"ContactTruth",
       "contacts { x_m: 0.01 force_n: 2 slipping: true shear_x_n: 0.1 } "
       "contacts { id: 1 force_n: 0.5 }"},
      {"TrackedPatches",
       "camera_id: 1 patches { name: 'left' warp: 0 parameters: [3, 4] "
       "center_px { x: 10 y: 20 } residual: 3.5 converged: true iterations: 7 }"},
      {"PointCloud",
       "frame: 'object' points_m: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6] primitive: PRIMITIVE_PLANE "
       "primitive_parameters: [0, 0, 1, 0.05, 0, 0, 0] surface_rms_error_m: 0.001"},
      {"GripperCommand",
       "phase: FUSION_PHASE_MAINTAIN v_tool_m_s: -0.001 v_gripper_m_s: 0.002 "
       "finger_closing_m_s: [0.001, -0.003] roll_rad_s: 0.1 repush_finger: 1 "
       "repush_m_s { x: 0.0005 z: 0.002 } flags: 12 finger_force_n: [1.0, 0.9] "
       "desired_force_n: 1.1"},
      {"FusionState",
       "phase: 1 phase_entered_ns: 5 p_tact_diagonal: [1, 1, 0, 0, 0, 1] "
       "p_vis_diagonal: [0, 0, 1, 1, 1, 0] tactile_priority: true visual_error_norm: 2.5"},
      {"SensorPose",
       "sensor_id: 1 frame: 'left_sensor' base: 'world' valid: true "
       "x_ws { rotation { z: 0.6 w: 0.8 } translation_m { x: 0.1 y: -0.02 z: 0.3 } }"},
      {"FramePose",
       "base: 'world' body: 'tool' x_ab { rotation { x: 0.6 w: 0.8 } translation_m { z: 0.25 } }"},
      {"ServoStatus",
       "valid: true error_px { x: 3 y: -4 } error_px { x: -1 y: 2.5 } error_norm_px: 5.6 "
       "speed_m_s: 0.01 robot_w_m { x: 0.05 z: 0.8 } depth_m: [0.8, 0.85] triangulated: true "
       "sigma_min: 100 sigma_max: 800 damping: 2"},
      {"PlantTruth",
       "time_s: 1.5 x_wt { translation_m { z: 0.1 } } x_wo { rotation { z: 0.6 w: 0.8 } } "
       "opening_m: 0.04 object_state: PLANT_OBJECT_STATE_HELD object_mass_kg: 0.1 "
       "contacts { in_contact: true normal_force_n: 1.5 x_m: 0.001 force_w_n { x: 1.5 z: 0.1 } } "
       "contacts { in_contact: true normal_force_n: 1.4 normal_w { x: -1 } } "
       "ft_force_n { z: -0.2 } ft_torque_n_m { x: 0.01 }"},
      {"CameraTruth",
       "camera_id: 1 index: 7 time_s: 0.25 x_co { translation_m { z: 0.8 } } "
       "markers { id: 3 size_m: 0.03 corners_px [{ x: 1 y: 2 }, { x: 3 y: 4 }, { x: 5 y: 6 }, "
       "{ x: 7 y: 8 }] visible: true } "
       "patches { name: 'corner' size_m: 0.02 center_px { x: 5 y: 6 } corners_px [{ x: 1 }, "
       "{ x: 2 }, { x: 3 }, { x: 4 }] h_from_first: [1, 0, 2, 0, 1, 3, 0, 0, 1] "
       "affine_from_first: [1, 0, 2, 0, 1, 3] visible: true }"},
      {"OpticalForces",
       "sensor_id: 1 baseline_ready: true flags: 4 max_force_element: 1 "
       "repush_direction_s { z: 1 } total_normal_n: 1.2 stiffness: STIFFNESS_CLASS_HARD "
       "elements { centroid_x_px: 30 centroid_y_px: 40 } "
       "elements { linear_force_n: 1.1 contact_pixels: 12 force_n { x: 0.1 z: 1.2 } flags: 4 }"},
      {"OpticalTruth",
       "phase: PHASE_SHEAR max_force_element: 0 "
       "elements { normal_n: 1.5 shear_x_n: 0.2 centre_x_px: 30 centre_y_px: 40 radius_px: 5 }"},
  };
  const auto found = kText.find(type_name);
  return found == kText.end() ? std::string() : found->second;
}

/// Serialized sample `i` of `wire`: header seq i and origin 1000 + i, and as many fields
/// set as the type's converter accepts: an explicit sample (ExplicitSampleText, varied by
/// its header only), else every singular field and sub-message, else the top-level scalars,
/// else the header alone. `level` says which one (3, 2, 1, 0).
inline std::string SampleBytes(const WireType& wire, int i, int* level = nullptr) {
  for (int attempt = 3; attempt >= 0; --attempt) {
    std::unique_ptr<google::protobuf::Message> m = NewMessage(wire);
    if (attempt == 3) {
      // Types whose converter wants more than reflection can guess (exact repeated sizes).
      const std::string text = ExplicitSampleText(wire.type_name());
      if (text.empty() || !google::protobuf::TextFormat::ParseFromString(text, m.get())) continue;
    }
    if (attempt == 2 || attempt == 1) FillScalars(*m, i, attempt == 2);
    const google::protobuf::FieldDescriptor* header = m->GetDescriptor()->FindFieldByName("header");
    google::protobuf::Message* h = m->GetReflection()->MutableMessage(m.get(), header);
    h->GetReflection()->SetUInt64(h, h->GetDescriptor()->FindFieldByName("seq"),
                                  static_cast<std::uint64_t>(i));
    h->GetReflection()->SetInt64(h, h->GetDescriptor()->FindFieldByName("origin_ns"), 1000 + i);
    const std::string bytes = m->SerializeAsString();
    WireFeeder probe(wire);
    SimulatedClock clock;
    probe.set_clock(&clock);
    if (probe.Emit(bytes)) {
      if (level != nullptr) *level = attempt;
      return bytes;
    }
  }
  return {};
}

/// `bytes` parsed as `wire`'s message with the header cleared (what the payload says).
inline std::unique_ptr<google::protobuf::Message> PayloadOf(const WireType& wire,
                                                            const std::string& bytes) {
  std::unique_ptr<google::protobuf::Message> m = NewMessage(wire);
  if (!m->ParseFromString(bytes)) return nullptr;
  m->GetReflection()->ClearField(m.get(), m->GetDescriptor()->FindFieldByName("header"));
  return m;
}

/// Whether two serialized messages of `wire` carry the same payload (headers ignored).
inline bool SamePayload(const WireType& wire, const std::string& a, const std::string& b) {
  auto ma = PayloadOf(wire, a);
  auto mb = PayloadOf(wire, b);
  return ma && mb && google::protobuf::util::MessageDifferencer::Equals(*ma, *mb);
}

}  // namespace vtp::io::testing
