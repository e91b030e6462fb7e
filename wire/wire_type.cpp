#include "wire/wire_type.h"

#include "pipeline/config_error.h"

#include <google/protobuf/descriptor.h>

namespace vtp::io {

std::string WireType::dds_type_name() const { return "vtp::" + descriptor().name(); }

const WireType* FindWireType(std::string_view type_name) {
  for (const WireType* type : AllWireTypes()) {
    if (type->type_name() == type_name) return type;
  }
  return nullptr;
}

const WireType* FindWireTypeByWireName(std::string_view name) {
  for (const WireType* type : AllWireTypes()) {
    if (type->descriptor().full_name() == name || type->dds_type_name() == name) return type;
  }
  return nullptr;
}

std::string WireTypeNames() {
  std::string names;
  for (const WireType* type : AllWireTypes()) {
    if (!names.empty()) names += ", ";
    names += type->type_name();
  }
  return names;
}

void RequireStreamTypes(const std::vector<std::string>& streams,
                        const std::vector<std::string>& types) {
  Require(streams.size() == types.size(), "types", types.size(),
          "needs one type per stream (" + std::to_string(streams.size()) + " streams)");
  for (std::size_t i = 0; i < streams.size(); ++i) {
    Require(!streams[i].empty(), "streams", "\"\"", "a stream name must not be empty");
    for (std::size_t j = 0; j < i; ++j) {
      Require(streams[j] != streams[i], "streams", streams[i], "is listed twice");
    }
    Require(FindWireType(types[i]) != nullptr, "types", types[i],
            "has no wire type (types: " + WireTypeNames() + ")");
  }
}

}  // namespace vtp::io
