#include "record/schema_set.h"

#include <set>
#include <stdexcept>

#include <google/protobuf/descriptor.pb.h>
#include <google/protobuf/util/json_util.h>

namespace vtp::record {

namespace {

void AddFile(const google::protobuf::FileDescriptor* file, std::set<std::string>& seen,
             google::protobuf::FileDescriptorSet& set) {
  if (!seen.insert(file->name()).second) return;
  for (int i = 0; i < file->dependency_count(); ++i) AddFile(file->dependency(i), seen, set);
  file->CopyTo(set.add_file());
}

}  // namespace

std::string BuildDescriptorSet(const std::vector<const google::protobuf::Descriptor*>& messages) {
  google::protobuf::FileDescriptorSet set;
  std::set<std::string> seen;
  for (const google::protobuf::Descriptor* m : messages) AddFile(m->file(), seen, set);
  return set.SerializeAsString();
}

SchemaPool::SchemaPool(std::string_view descriptor_set) {
  google::protobuf::FileDescriptorSet set;
  if (!set.ParseFromArray(descriptor_set.data(), static_cast<int>(descriptor_set.size()))) {
    throw std::runtime_error("the descriptor set does not parse as a FileDescriptorSet");
  }
  for (const google::protobuf::FileDescriptorProto& file : set.file()) {
    if (pool_.FindFileByName(file.name()) != nullptr) continue;
    if (pool_.BuildFile(file) == nullptr) {
      throw std::runtime_error("schema file '" + file.name() +
                               "' does not build (missing import or bad definition)");
    }
    files_.push_back(file.name());
  }
}

const google::protobuf::Descriptor* SchemaPool::Find(const std::string& full_name) const {
  return pool_.FindMessageTypeByName(full_name);
}

std::unique_ptr<google::protobuf::Message> SchemaPool::Parse(
    const google::protobuf::Descriptor& type, std::string_view bytes) {
  const google::protobuf::Message* prototype = factory_.GetPrototype(&type);
  if (prototype == nullptr) return nullptr;
  std::unique_ptr<google::protobuf::Message> m(prototype->New());
  if (!m->ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) return nullptr;
  return m;
}

bool SchemaPool::ToJson(const google::protobuf::Descriptor& type, std::string_view bytes,
                        std::string& json, std::string& error) {
  const std::unique_ptr<google::protobuf::Message> m = Parse(type, bytes);
  if (m == nullptr) {
    error = "payload does not parse as " + type.full_name();
    return false;
  }
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;
  json.clear();
  const auto status = google::protobuf::util::MessageToJsonString(*m, &json, options);
  if (!status.ok()) {
    error = std::string(status.message());
    return false;
  }
  return true;
}

}  // namespace vtp::record
