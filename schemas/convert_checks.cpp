#include "schemas/convert_checks.h"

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

bool CheckFinite(double value, std::string_view where, std::string* why) {
  if (std::isfinite(value)) return true;
  return Reject(why, where, "is " + std::to_string(value) + ", must be finite");
}

}  // namespace vtp::convert
