#include "stages/io/wire_type.h"

#include <memory>

#include "stages/io/proto_wire_type.h"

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

namespace vtp::io::internal {

namespace {
constexpr std::size_t kArenaBlockBytes = 256 * 1024;
struct ThreadBlock {
  std::unique_ptr<char[]> bytes;
  bool leased = false;
};
thread_local ThreadBlock t_block;
}  // namespace

ArenaBlockLease::ArenaBlockLease() {
  if (t_block.leased) return;
  if (!t_block.bytes) t_block.bytes = std::make_unique<char[]>(kArenaBlockBytes);
  t_block.leased = true;
  data_ = t_block.bytes.get();
  size_ = kArenaBlockBytes;
}

ArenaBlockLease::~ArenaBlockLease() {
  if (data_ != nullptr) t_block.leased = false;
}

}  // namespace vtp::io::internal
