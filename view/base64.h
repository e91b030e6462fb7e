#pragma once
/// @file
/// Base64 (RFC 4648, with padding), for the schemas in `advertise`.

#include <optional>
#include <string>
#include <string_view>

namespace vtp::view {

std::string Base64Encode(std::string_view bytes);
/// The bytes, or nullopt when `text` is not padded base64.
std::optional<std::string> Base64Decode(std::string_view text);

}  // namespace vtp::view
