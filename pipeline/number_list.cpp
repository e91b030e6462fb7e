#include "pipeline/number_list.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "pipeline/config_error.h"

namespace vtp {

std::vector<double> ParseNumberList(const std::string& text, const std::string& field,
                                    std::size_t count) {
  std::string spaced = text;
  std::replace(spaced.begin(), spaced.end(), ',', ' ');
  std::istringstream in(spaced);
  std::vector<double> out;
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    const double x = std::strtod(token.c_str(), &end);
    Require(end != token.c_str() && *end == '\0' && std::isfinite(x), field, '"' + text + '"',
            "'" + token + "' is not a finite number");
    out.push_back(x);
  }
  Require(out.size() == count, field, '"' + text + '"',
          "must be " + std::to_string(count) + " numbers separated by spaces or commas");
  return out;
}

}  // namespace vtp
