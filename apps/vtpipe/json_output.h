#pragma once
/// @file
/// The JSON the `vtpipe` commands print (`--json`), written with nlohmann-json: the same
/// library as the runtime's `--stats-json` (pipeline/stats_report.cpp), so strings are
/// escaped in one place and every number is a JSON number.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

namespace vtp::cli {

using Json = nlohmann::ordered_json;  // keys in the order they are set, for readers

/// `value` compact on one line, then a newline. Invalid UTF-8 in a string (a file name
/// is any bytes) is written as U+FFFD rather than thrown.
inline void PrintJsonLine(std::ostream& out, const Json& value) {
  out << value.dump(-1, ' ', false, Json::error_handler_t::replace) << "\n";
}

/// `v` rounded as printf's `format` prints it (e.g. "%.6g"): the commands report no more
/// digits than the measurement carries. NaN or infinite stays so, and is written as null.
inline double Rounded(double v, const char* format) {
  if (!std::isfinite(v)) return v;
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return std::strtod(buffer, nullptr);
}

}  // namespace vtp::cli
