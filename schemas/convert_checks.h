#pragma once
/// @file
/// Small helpers the FromProto functions share: reporting why a message was rejected,
/// and the range checks of fixed-capacity payloads.

#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>

#include <google/protobuf/repeated_field.h>

namespace vtp::convert {

/// Writes "`where`: `what`" to `why` (when not null) and returns false, so a check reads
/// `if (bad) return Reject(why, "ContactSet.contacts", "9 entries, at most 8");`.
bool Reject(std::string* why, std::string_view where, std::string_view what);

/// All values finite (no NaN or infinity).
template <class T>
bool AllFinite(const google::protobuf::RepeatedField<T>& values) {
  for (const T v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

/// Checks a count of repeated entries against a fixed capacity.
bool CheckCount(int count, int capacity, std::string_view where, std::string* why);
/// Checks that a name fits a FixedString of `capacity` characters.
bool CheckName(const std::string& name, std::size_t capacity, std::string_view where,
               std::string* why);
/// Checks that `value` is finite.
bool CheckFinite(double value, std::string_view where, std::string* why);

}  // namespace vtp::convert
