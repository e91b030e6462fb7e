#pragma once
/// @file
/// The schemas a .vtlog file carries: a serialized google.protobuf.FileDescriptorSet of
/// the recorded messages' .proto files and everything they import, so a reader decodes
/// the file with no schemas compiled in (SchemaPool, DynamicMessageFactory).

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/dynamic_message.h>
#include <google/protobuf/message.h>

namespace vtp::record {

/// The FileDescriptorSet of the files defining `messages`, with all transitive
/// imports, each file once, imports before the files that use them.
std::string BuildDescriptorSet(const std::vector<const google::protobuf::Descriptor*>& messages);

/// Messages decoded from a file's own descriptor set.
class SchemaPool {
 public:
  /// Throws std::runtime_error when the bytes are not a consistent FileDescriptorSet.
  explicit SchemaPool(std::string_view descriptor_set);

  /// The message type by full name ("vtp.v1.ContactSet"), or nullptr.
  const google::protobuf::Descriptor* Find(const std::string& full_name) const;
  /// The .proto files in the set, in order.
  const std::vector<std::string>& files() const { return files_; }

  /// A new message of `type` parsed from `bytes`, or nullptr when they do not parse.
  std::unique_ptr<google::protobuf::Message> Parse(const google::protobuf::Descriptor& type,
                                                   std::string_view bytes);
  /// Protobuf JSON (field names as in the .proto, defaults printed) of `bytes`, or
  /// false with `error` set.
  bool ToJson(const google::protobuf::Descriptor& type, std::string_view bytes, std::string& json,
              std::string& error);

 private:
  google::protobuf::DescriptorPool pool_;
  google::protobuf::DynamicMessageFactory factory_{&pool_};
  std::vector<std::string> files_;
};

}  // namespace vtp::record
