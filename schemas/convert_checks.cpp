#include "schemas/convert_checks.h"

#include <algorithm>
#include <cstdio>

namespace vtp::convert {

bool Reject(std::string* why, std::string_view where, std::string_view what) {
  if (why != nullptr) {
    why->assign(where);
    why->append(": ");
    why->append(what);
  }
  return false;
}

bool CheckCount(int count, int capacity, std::string_view where, std::string* why) {
  if (count <= capacity) return true;
  return Reject(why, where,
                std::to_string(count) + " entries, at most " + std::to_string(capacity));
}

bool CheckName(const std::string& name, std::size_t capacity, std::string_view where,
               std::string* why) {
  if (name.size() <= capacity) return true;
  return Reject(why, where,
                "'" + name + "' has " + std::to_string(name.size()) + " bytes, at most " +
                    std::to_string(capacity));
}

bool RejectNotFinite(double value, std::string_view where, std::string* why) {
  return Reject(why, where, "is " + std::to_string(value) + ", must be finite");
}

EntryField::EntryField(std::string_view list, int index, std::string_view field) {
  const int n = std::snprintf(text_, sizeof text_, "%.*s[%d].%.*s", static_cast<int>(list.size()),
                              list.data(), index, static_cast<int>(field.size()), field.data());
  size_ = n < 0 ? 0 : std::min(static_cast<std::size_t>(n), sizeof text_ - 1);
}

bool CheckFiniteFields(std::initializer_list<std::pair<std::string_view, double>> fields,
                       std::string_view list, int index, std::string* why) {
  for (const auto& [name, value] : fields) {
    if (!std::isfinite(value)) return RejectNotFinite(value, EntryField(list, index, name), why);
  }
  return true;
}

}  // namespace vtp::convert
