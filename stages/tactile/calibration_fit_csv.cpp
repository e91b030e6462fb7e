#include "stages/tactile/calibration_fit_csv.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <string_view>
#include <vector>

#include "pipeline/config_error.h"

namespace vtp {

namespace {

[[noreturn]] void Fail(const std::string& path, int line, const std::string& problem) {
  throw ConfigError("csv", path + ":" + std::to_string(line) + ": " + problem);
}

std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    std::string_view f =
        line.substr(start, comma == std::string_view::npos ? comma : comma - start);
    while (!f.empty() && (f.front() == ' ' || f.front() == '\t')) f.remove_prefix(1);
    while (!f.empty() && (f.back() == ' ' || f.back() == '\t' || f.back() == '\r')) {
      f.remove_suffix(1);
    }
    fields.push_back(f);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

/// Lines that hold data: skips blanks, comments and a header starting with load_id.
/// Calls `row(line_number, fields)` for the others.
template <class F>
void ForEachRow(const std::string& path, F&& row) {
  std::ifstream in(path);
  if (!in) Fail(path, 0, "cannot open the file");
  std::string text;
  int line = 0;
  bool first = true;
  while (std::getline(in, text)) {
    ++line;
    std::string_view v = text;
    while (!v.empty() && (v.back() == '\r' || v.back() == ' ')) v.remove_suffix(1);
    std::size_t lead = v.find_first_not_of(" \t");
    if (lead == std::string_view::npos || v[lead] == '#') continue;
    std::vector<std::string_view> fields = SplitFields(v);
    if (first && fields.front() == "load_id") {
      first = false;
      continue;
    }
    first = false;
    row(line, fields);
  }
  if (in.bad()) Fail(path, line, "read error");
}

double ParseNumber(const std::string& path, int line, std::string_view text,
                   std::string_view what) {
  double v = 0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') ++begin;
  const auto result = std::from_chars(begin, end, v);
  if (text.empty() || result.ec != std::errc() || result.ptr != end) {
    Fail(path, line, std::string(what) + ": '" + std::string(text) + "' is not a number");
  }
  if (!std::isfinite(v)) {
    Fail(path, line, std::string(what) + ": '" + std::string(text) + "' is not finite");
  }
  return v;
}

int ParseLoadId(const std::string& path, int line, std::string_view text) {
  int v = 0;
  const auto result = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || result.ec != std::errc() || result.ptr != text.data() + text.size()) {
    Fail(path, line, "load_id: '" + std::string(text) + "' is not an integer");
  }
  return v;
}

std::string Number(double v) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

}  // namespace

CalibrationRecording ReadCalibrationCsv(const std::string& path, const std::string& pressure_path,
                                        int rows, int cols) {
  if (rows <= 0 || cols <= 0) {
    throw ConfigError("csv", path + ": rows and cols must be positive");
  }
  const auto n = static_cast<std::size_t>(rows * cols);
  std::map<int, std::vector<double>> fields;
  if (!pressure_path.empty()) {
    ForEachRow(pressure_path, [&](int line, const std::vector<std::string_view>& f) {
      if (f.size() != n + 1) {
        Fail(pressure_path, line,
             std::to_string(f.size()) + " columns; expected " + std::to_string(n + 1) +
                 " (load_id, then " + std::to_string(n) + " pressures)");
      }
      const int id = ParseLoadId(pressure_path, line, f[0]);
      std::vector<double> p(n);
      for (std::size_t i = 0; i < n; ++i) {
        p[i] = ParseNumber(pressure_path, line, f[i + 1], "p_" + std::to_string(i));
      }
      if (!fields.emplace(id, std::move(p)).second) {
        Fail(pressure_path, line, "load_id " + std::to_string(id) + " is given twice");
      }
    });
  }
  CalibrationRecording rec;
  rec.rows = rows;
  rec.cols = cols;
  ForEachRow(path, [&](int line, const std::vector<std::string_view>& f) {
    if (f.size() != n + 4) {
      Fail(path, line,
           std::to_string(f.size()) + " columns; expected " + std::to_string(n + 4) +
               " (load_id, t_s, known_kind, known_value, then " + std::to_string(n) + " taxels)");
    }
    CalibrationSample s;
    s.load_id = ParseLoadId(path, line, f[0]);
    s.t_s = ParseNumber(path, line, f[1], "t_s");
    const double value = ParseNumber(path, line, f[3], "known_value");
    if (f[2] == "uniform") {
      s.pressure_pa.assign(n, value);
    } else if (f[2] == "field") {
      const auto it = fields.find(s.load_id);
      if (it == fields.end()) {
        Fail(path, line,
             "known_kind field: load_id " + std::to_string(s.load_id) +
                 (pressure_path.empty() ? " needs a pressure file (--pressure)"
                                        : " is not in " + pressure_path));
      }
      s.pressure_pa = it->second;
      for (double& p : s.pressure_pa) p *= value;
    } else {
      Fail(path, line, "known_kind: '" + std::string(f[2]) + "' is not uniform or field");
    }
    s.raw_counts.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      s.raw_counts[i] =
          static_cast<float>(ParseNumber(path, line, f[i + 4], "taxel_" + std::to_string(i)));
    }
    rec.samples.push_back(std::move(s));
  });
  if (rec.samples.empty()) Fail(path, 0, "no frames");
  return rec;
}

void WriteCalibrationCsv(const std::string& path, const std::string& pressure_path,
                         const CalibrationRecording& rec) {
  std::ofstream out(path);
  if (!out) throw ConfigError("csv", path + ": cannot open for writing");
  std::ofstream field_out;
  const auto n = static_cast<std::size_t>(rec.taxels());
  out << "# vtpipe calibration recording: " << rec.rows << " x " << rec.cols << " taxels, sensor "
      << rec.sensor_id << "\nload_id,t_s,known_kind,known_value";
  for (std::size_t i = 0; i < n; ++i) out << ",taxel_" << i;
  out << "\n";
  std::map<int, bool> written;
  for (const CalibrationSample& s : rec.samples) {
    bool uniform = true;
    for (double p : s.pressure_pa) uniform = uniform && p == s.pressure_pa.front();
    out << s.load_id << "," << Number(s.t_s) << ",";
    if (uniform) {
      out << "uniform," << Number(s.pressure_pa.front());
    } else {
      out << "field,1";
      if (!field_out.is_open()) {
        if (pressure_path.empty())
          throw ConfigError("csv", path + ": field frames need a pressure file");
        field_out.open(pressure_path);
        if (!field_out) throw ConfigError("csv", pressure_path + ": cannot open for writing");
        field_out << "load_id";
        for (std::size_t i = 0; i < n; ++i) field_out << ",p_" << i;
        field_out << "\n";
      }
      if (!written[s.load_id]) {
        written[s.load_id] = true;
        field_out << s.load_id;
        for (double p : s.pressure_pa) field_out << "," << Number(p);
        field_out << "\n";
      }
    }
    for (float c : s.raw_counts) out << "," << Number(c);
    out << "\n";
  }
  if (!out) throw ConfigError("csv", path + ": write failed");
}

}  // namespace vtp
