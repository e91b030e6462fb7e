#include "apps/plot/log_data.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string_view>

#include "record/log_reader.h"
#include "schemas/fusion_convert.h"
#include "schemas/fusion_payloads_convert.h"
#include "schemas/grasp_convert.h"
#include "schemas/plant_convert.h"
#include "schemas/servo_convert.h"
#include "schemas/tactile_convert.h"
#include "wire/wire_type.h"

namespace vtp::plot {

namespace {

/// Parses `bytes` as Proto and converts them with the schemas' checks.
template <class Proto, class T>
bool Decode(std::string_view bytes, T* out, std::string* why) {
  Proto proto;
  if (bytes.size() > static_cast<std::size_t>(INT32_MAX) ||
      !proto.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    *why = "does not parse as " + Proto::descriptor()->full_name();
    return false;
  }
  return FromProto(proto, out, why);
}

Series& SeriesNamed(std::vector<Series>& list, const std::string& label) {
  for (Series& s : list) {
    if (s.label == label) return s;
  }
  list.push_back({label, {}, {}});
  return list.back();
}

/// What one record adds to the data, by the in-process type of its stream.
class Collector {
 public:
  explicit Collector(LogData& data) : data_(data) {}

  bool Add(std::string_view type, const std::string& stream, double t, std::string_view bytes,
           std::string* why) {
    if (type == "PlantTruth") return AddPlantTruth(stream, t, bytes, why);
    if (type == "ContactSet") return AddContactSet(stream, t, bytes, why);
    if (type == "GripperCommand") return AddGripperCommand(stream, t, bytes, why);
    if (type == "PhaseEvent") return AddPhaseEvent(t, bytes, why);
    if (type == "TactileServoStatus") return AddTactileServoStatus(stream, t, bytes, why);
    if (type == "ServoStatus") return AddServoStatus(stream, t, bytes, why);
    if (type == "PointCloud") return AddPointCloud(stream, t, bytes, why);
    return true;  // a type no figure uses
  }

  /// Whether any figure uses streams of this type.
  static bool Plottable(std::string_view type) {
    for (const char* t : {"PlantTruth", "ContactSet", "GripperCommand", "PhaseEvent",
                          "TactileServoStatus", "ServoStatus", "PointCloud"}) {
      if (type == t) return true;
    }
    return false;
  }

 private:
  // Several streams of one type get their stream name in the label.
  std::string Label(const std::string& stream, const std::string& what) {
    return what + " (" + stream + ")";
  }

  bool AddPlantTruth(const std::string& stream, double t, std::string_view bytes,
                     std::string* why) {
    PlantTruth truth;
    if (!Decode<v1::PlantTruth>(bytes, &truth, why)) return false;
    const char* fingers[] = {"left finger", "right finger"};
    for (int i = 0; i < 2; ++i) {
      SeriesNamed(data_.plant_forces, Label(stream, fingers[i]))
          .Add(t, truth.contacts[static_cast<std::size_t>(i)].normal_force_n);
    }
    SeriesNamed(data_.ft_force, Label(stream, "|F| mount F/T")).Add(t, truth.ft_force_n.norm());
    // The object's offset from the grasp centre along the closing axis y_T, and how far it
    // has moved from where it first stood.
    const Eigen::Vector3d p_TO_T =
        truth.X_WT.rotation.conjugate() * (truth.X_WO.translation_m - truth.X_WT.translation_m);
    Series& off = SeriesNamed(data_.position_errors, Label(stream, "object off grasp centre"));
    off.Add(t, 1e3 * p_TO_T.y());
    Series& moved = SeriesNamed(data_.position_errors, Label(stream, "object moved from start"));
    auto [start, fresh] = object_start_.try_emplace(stream, truth.X_WO.translation_m);
    (void)fresh;
    moved.Add(t, 1e3 * (truth.X_WO.translation_m - start->second).norm());
    return true;
  }

  bool AddContactSet(const std::string& stream, double t, std::string_view bytes,
                     std::string* why) {
    ContactSet set;
    if (!Decode<v1::ContactSet>(bytes, &set, why)) return false;
    double total = 0;
    for (int i = 0; i < set.count; ++i) total += set.contacts[static_cast<std::size_t>(i)].force_n;
    SeriesNamed(data_.contact_set_forces, stream + " total").Add(t, total);
    return true;
  }

  bool AddGripperCommand(const std::string& stream, double t, std::string_view bytes,
                         std::string* why) {
    GripperCommand c;
    if (!Decode<v1::GripperCommand>(bytes, &c, why)) return false;
    SeriesNamed(data_.command_forces, Label(stream, "finger 1")).Add(t, c.finger_force_n[0]);
    SeriesNamed(data_.command_forces, Label(stream, "finger 2")).Add(t, c.finger_force_n[1]);
    SeriesNamed(data_.desired_force, Label(stream, "desired")).Add(t, c.desired_force_n);
    return true;
  }

  bool AddPhaseEvent(double t, std::string_view bytes, std::string* why) {
    PhaseEvent e;
    if (!Decode<v1::PhaseEvent>(bytes, &e, why)) return false;
    data_.phases.push_back(
        {t, static_cast<int>(e.from), static_cast<int>(e.to), std::string(e.reason.view())});
    return true;
  }

  bool AddTactileServoStatus(const std::string& stream, double t, std::string_view bytes,
                             std::string* why) {
    TactileServoStatus s;
    if (!Decode<v1::TactileServoStatus>(bytes, &s, why)) return false;
    // Out of contact the error is meaningless (the servo seeks contact): a gap.
    const double dx = s.in_contact ? 1e3 * s.error[0] : NAN;
    const double dy = s.in_contact ? 1e3 * s.error[1] : NAN;
    SeriesNamed(data_.contact_errors, Label(stream, "dx")).Add(t, dx);
    SeriesNamed(data_.contact_errors, Label(stream, "dy")).Add(t, dy);
    return true;
  }

  bool AddServoStatus(const std::string& stream, double t, std::string_view bytes,
                      std::string* why) {
    ServoStatus s;
    if (!Decode<v1::ServoStatus>(bytes, &s, why)) return false;
    SeriesNamed(data_.visual_errors, Label(stream, "|e|")).Add(t, s.valid ? s.error_norm_px : NAN);
    return true;
  }

  bool AddPointCloud(const std::string& stream, double t, std::string_view bytes,
                     std::string* why) {
    if (!scratch_cloud_) scratch_cloud_ = std::make_unique<PointCloud>();
    if (!Decode<v1::PointCloud>(bytes, scratch_cloud_.get(), why)) return false;
    std::swap(data_.cloud, scratch_cloud_);
    data_.cloud_stream = stream;
    data_.cloud_t_s = t;
    return true;
  }

  LogData& data_;
  std::unique_ptr<PointCloud> scratch_cloud_;
  std::map<std::string, Eigen::Vector3d> object_start_;
};

/// Drops the "(stream)" suffix of labels when a list holds one stream's series only.
void ShortenLabels(std::vector<Series>& list) {
  std::string stream;
  for (const Series& s : list) {
    const auto open = s.label.rfind(" (");
    if (open == std::string::npos) return;
    const std::string mine = s.label.substr(open);
    if (!stream.empty() && mine != stream) return;
    stream = mine;
  }
  for (Series& s : list) s.label.erase(s.label.rfind(" ("));
}

}  // namespace

const std::vector<Series>& LogData::finger_forces() const {
  if (!plant_forces.empty()) return plant_forces;
  if (!contact_set_forces.empty()) return contact_set_forces;
  return command_forces;
}

LogData ReadLog(const std::string& path) {
  std::unique_ptr<record::LogReader> reader;
  try {
    reader = record::LogReader::Open(path);
  } catch (const record::LogError& e) {
    throw PlotError(std::string("cannot read the log: ") + e.what());
  }
  LogData data;
  data.path = path;
  const record::LogHeader& header = reader->header();
  for (const record::ChannelInfo& c : header.channels) {
    const io::WireType* wire = io::FindWireTypeByWireName(c.type);
    data.streams.push_back(c.stream + " (" + (wire ? std::string(wire->type_name()) : c.type) +
                           ")");
  }
  Collector collector(data);
  std::optional<std::int64_t> first_ns;
  record::LogRecord rec;
  std::string why;
  while (reader->Next(rec)) {
    if (!first_ns) first_ns = rec.stamp_ns;
    const double t = static_cast<double>(rec.stamp_ns - *first_ns) * 1e-9;
    ++data.records;
    data.end_s = std::max(data.end_s, t);
    const record::ChannelInfo* c = header.FindChannel(rec.channel);
    const io::WireType* wire = c ? io::FindWireTypeByWireName(c->type) : nullptr;
    if (wire == nullptr || !Collector::Plottable(wire->type_name())) continue;
    if (!collector.Add(wire->type_name(), c->stream, t, rec.payload, &why)) {
      if (data.skipped++ == 0) {
        data.warnings.push_back(path + ": record at offset " + std::to_string(rec.offset) + " on " +
                                c->stream + " skipped: " + why);
      }
    }
  }
  if (data.skipped > 1) {
    data.warnings.push_back(path + ": " + std::to_string(data.skipped) +
                            " records did not decode and were skipped");
  }
  for (const record::LogDamage& d : reader->damage()) {
    data.warnings.push_back(path + ": damaged bytes " + std::to_string(d.offset) + ".." +
                            std::to_string(d.offset + d.bytes) + " skipped" +
                            (d.at_tail ? " (cut-off tail)" : "") + ": " + d.reason);
  }
  for (auto* list :
       {&data.plant_forces, &data.command_forces, &data.desired_force, &data.contact_errors,
        &data.position_errors, &data.visual_errors, &data.ft_force}) {
    ShortenLabels(*list);
  }
  return data;
}

}  // namespace vtp::plot
