#include "stages/io/wire_type.h"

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

}  // namespace vtp::io
