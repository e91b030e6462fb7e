#include "stages/io/wire_type.h"

#include <memory>

#include "pipeline/config_error.h"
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
