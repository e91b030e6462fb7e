#include "stages/tactile/calibration_file.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <stdexcept>

#include "pipeline/config_error.h"

namespace vtp {
namespace {

constexpr int kMaxSide = 1024;

/// Parses one file, turning every problem into "path:line:col: problem".
class Reader {
 public:
  Reader(std::string path, std::string field) : path_(std::move(path)), field_(std::move(field)) {}

  YAML::Node Load() const {
    try {
      return YAML::LoadFile(path_);
    } catch (const YAML::BadFile&) {
      throw ConfigError(field_, path_ + ": cannot read the file");
    } catch (const YAML::Exception& e) {
      FailAt(e.mark, "YAML syntax error: " + e.msg);
    }
  }

  [[noreturn]] void FailAt(const YAML::Mark& mark, const std::string& problem) const {
    std::string where = path_;
    if (!mark.is_null()) {
      where += ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
    }
    throw ConfigError(field_, where + ": " + problem);
  }
  [[noreturn]] void Fail(const YAML::Node& node, const std::string& problem) const {
    FailAt(node.Mark(), problem);
  }

  double Number(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) Fail(node, what + " must be a number");
    double value = 0;
    if (!YAML::convert<double>::decode(node, value)) {
      Fail(node, what + " must be a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(value)) Fail(node, what + " is " + node.Scalar() + ": must be finite");
    return value;
  }

  float Float(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) Fail(node, what + " must be a number");
    float value = 0;  // as tactile_filters reads it: straight to float
    if (!YAML::convert<float>::decode(node, value)) {
      Fail(node, what + " must be a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(value)) Fail(node, what + " is " + node.Scalar() + ": must be finite");
    return value;
  }

  long long Integer(const YAML::Node& node, const std::string& what, long long lo,
                    long long hi) const {
    long long value = 0;
    if (!node.IsScalar() || !YAML::convert<long long>::decode(node, value)) {
      Fail(node, what + " must be an integer" +
                     (node.IsScalar() ? ", got '" + node.Scalar() + "'" : std::string()));
    }
    if (value < lo || value > hi) {
      Fail(node, what + " = " + std::to_string(value) + ": must be in " + std::to_string(lo) +
                     ".." + std::to_string(hi));
    }
    return value;
  }

  /// A tactile_filters map `input: value`, inputs strictly increasing in file order.
  PiecewiseLinear Pwl(const YAML::Node& node, const std::string& what) const {
    if (!node.IsMap()) Fail(node, what + " must be a map of input: value breakpoints");
    std::vector<float> xs, ys;
    for (auto it = node.begin(); it != node.end(); ++it) {
      const float x = Float(it->first, what + " breakpoint input");
      const float y = Float(it->second, what + " breakpoint value");
      if (!xs.empty() && !(x > xs.back())) {
        Fail(it->first, what + ": breakpoints must be strictly increasing, but " +
                            it->first.Scalar() + " follows " + std::to_string(xs.back()));
      }
      xs.push_back(x);
      ys.push_back(y);
    }
    if (xs.size() < 2) {
      Fail(node, what + " needs at least 2 breakpoints, got " + std::to_string(xs.size()));
    }
    return PiecewiseLinear(std::move(xs), std::move(ys));
  }

  /// One number for all taxels, rows·cols numbers, or rows lists of cols numbers.
  std::vector<double> PerTaxel(const YAML::Node& node, const std::string& what, int rows,
                               int cols) const {
    const auto n = static_cast<std::size_t>(rows * cols);
    if (node.IsScalar()) return std::vector<double>(n, Number(node, what));
    if (!node.IsSequence()) Fail(node, what + " must be a number or a list");
    std::vector<double> values;
    values.reserve(n);
    const bool nested = node.size() > 0 && node[0].IsSequence();
    if (!nested) {
      if (node.size() != n) {
        Fail(node, what + " has " + std::to_string(node.size()) + " values, expected rows·cols = " +
                       std::to_string(n) + " (or one number, or " + std::to_string(rows) +
                       " lists of " + std::to_string(cols) + ")");
      }
      for (std::size_t k = 0; k < n; ++k) {
        values.push_back(Number(node[k], what + " taxel " + std::to_string(k)));
      }
      return values;
    }
    if (node.size() != static_cast<std::size_t>(rows)) {
      Fail(node, what + " has " + std::to_string(node.size()) +
                     " rows, expected rows = " + std::to_string(rows));
    }
    for (int r = 0; r < rows; ++r) {
      const YAML::Node row = node[static_cast<std::size_t>(r)];
      if (!row.IsSequence() || row.size() != static_cast<std::size_t>(cols)) {
        Fail(row, what + " row " + std::to_string(r) + " has " +
                      (row.IsSequence() ? std::to_string(row.size()) : std::string("no")) +
                      " values, expected cols = " + std::to_string(cols));
      }
      for (int c = 0; c < cols; ++c) {
        values.push_back(Number(row[static_cast<std::size_t>(c)],
                                what + " [" + std::to_string(r) + ", " + std::to_string(c) + "]"));
      }
    }
    return values;
  }

  void CheckKeys(const YAML::Node& map, const std::set<std::string>& known,
                 const std::string& what) const {
    for (auto it = map.begin(); it != map.end(); ++it) {
      const std::string key = it->first.IsScalar() ? it->first.Scalar() : "";
      if (!known.contains(key)) Fail(it->first, "unknown key '" + key + "' in " + what);
    }
  }
  YAML::Node Required(const YAML::Node& map, const std::string& key) const {
    const YAML::Node node = map[key];
    if (!node.IsDefined()) Fail(map, "missing required key '" + key + "'");
    return node;
  }

 private:
  std::string path_;
  std::string field_;
};

/// The crosstalk matrix the file describes must be one CrosstalkSolver can solve.
void CheckSolvable(const Reader& reader, const YAML::Node& node, const CalibrationData& data) {
  try {
    CrosstalkSolver check(data.Coupling());
  } catch (const std::invalid_argument& e) {
    reader.Fail(node, e.what());
  }
}

/// `kernel: [[drow, dcol, c], ...]`: offsets within the array, none twice, not (0, 0),
/// Σ|c| < 1 (each taxel reads more of its own load than of all its neighbours together).
void ReadCrosstalkKernel(const Reader& reader, const YAML::Node& kernel, CalibrationData& data) {
  if (!kernel.IsSequence() || kernel.size() == 0) {
    reader.Fail(kernel, "crosstalk kernel must be a non-empty list of [drow, dcol, value]");
  }
  std::set<std::pair<int, int>> seen;
  double total = 0;
  for (std::size_t k = 0; k < kernel.size(); ++k) {
    const YAML::Node t = kernel[k];
    const std::string what = "crosstalk kernel tap " + std::to_string(k);
    if (!t.IsSequence() || t.size() != 3) reader.Fail(t, what + " must be [drow, dcol, value]");
    CouplingKernelTap tap;
    tap.drow =
        static_cast<int>(reader.Integer(t[0], what + " drow", -(data.rows - 1), data.rows - 1));
    tap.dcol =
        static_cast<int>(reader.Integer(t[1], what + " dcol", -(data.cols - 1), data.cols - 1));
    tap.value = reader.Number(t[2], what + " value");
    if (tap.drow == 0 && tap.dcol == 0) {
      reader.Fail(t, what + " is the offset (0, 0): a taxel's own reading is 1, not a kernel tap");
    }
    if (!seen.insert({tap.drow, tap.dcol}).second) {
      reader.Fail(t, what + " gives the offset (" + std::to_string(tap.drow) + ", " +
                         std::to_string(tap.dcol) + ") again");
    }
    total += std::abs(tap.value);
    data.crosstalk_kernel.push_back(tap);
  }
  if (!(total < 1)) {
    reader.Fail(kernel, "crosstalk kernel: the taps' magnitudes sum to " + std::to_string(total) +
                            ": must be below 1 (a taxel reads more of its own load than of "
                            "its neighbours')");
  }
}

void ReadCrosstalk(const Reader& reader, const YAML::Node& node, CalibrationData& data) {
  if (!node.IsMap()) {
    reader.Fail(node, "crosstalk must be a map with 'ratio', 'triplets' or 'kernel'");
  }
  reader.CheckKeys(node, {"ratio", "triplets", "symmetric", "kernel"}, "crosstalk");
  const YAML::Node ratio = node["ratio"];
  const YAML::Node triplets = node["triplets"];
  const YAML::Node symmetric = node["symmetric"];
  const YAML::Node kernel = node["kernel"];
  if (ratio.IsDefined() + triplets.IsDefined() + kernel.IsDefined() != 1) {
    reader.Fail(node, "crosstalk needs exactly one of 'ratio', 'triplets' and 'kernel'");
  }
  if (kernel.IsDefined()) {
    if (symmetric.IsDefined()) reader.Fail(symmetric, "crosstalk symmetric applies to triplets");
    ReadCrosstalkKernel(reader, kernel, data);
    CheckSolvable(reader, node, data);
    return;
  }
  if (symmetric.IsDefined()) {
    if (!triplets.IsDefined()) reader.Fail(symmetric, "crosstalk symmetric applies to triplets");
    bool value = true;
    if (!symmetric.IsScalar() || !YAML::convert<bool>::decode(symmetric, value)) {
      reader.Fail(symmetric, "crosstalk symmetric must be true or false");
    }
    data.crosstalk_symmetric = value;
  }
  if (ratio.IsDefined()) {
    data.crosstalk_ratio = reader.Number(ratio, "crosstalk ratio");
    if (data.crosstalk_ratio < 0 || data.crosstalk_ratio >= 0.25) {
      reader.Fail(ratio, "crosstalk ratio = " + ratio.Scalar() +
                             ": must be in [0, 0.25) (C must stay positive definite)");
    }
    return;
  }
  if (!triplets.IsSequence()) reader.Fail(triplets, "crosstalk triplets must be a list");
  const long long last = data.taxels() - 1;
  std::set<std::pair<int, int>> seen;
  const bool sym = data.crosstalk_symmetric;
  for (std::size_t k = 0; k < triplets.size(); ++k) {
    const YAML::Node t = triplets[k];
    const std::string what = "crosstalk triplet " + std::to_string(k);
    if (!t.IsSequence() || t.size() != 3) reader.Fail(t, what + " must be [i, j, value]");
    CouplingEntry e;
    e.i = static_cast<int>(reader.Integer(t[0], what + " i", 0, last));
    e.j = static_cast<int>(reader.Integer(t[1], what + " j", 0, last));
    e.value = reader.Number(t[2], what + " value");
    if (!seen.insert(sym ? std::pair{std::min(e.i, e.j), std::max(e.i, e.j)} : std::pair{e.i, e.j})
             .second) {
      reader.Fail(t, what + " couples taxels " + std::to_string(e.i) + " and " +
                         std::to_string(e.j) + " again" +
                         (sym ? " (one entry per pair: it is symmetric)" : ""));
    }
    data.crosstalk_triplets.push_back(e);
  }
  CheckSolvable(reader, node, data);
}

CalibrationData ReadDocument(const Reader& reader, const YAML::Node& root) {
  if (!root.IsMap()) reader.Fail(root, "a calibration file is a YAML map");
  reader.CheckKeys(root,
                   {"format", "version", "sensor_id", "rows", "cols", "gain_pa_per_count",
                    "offset_counts", "pwl", "dead", "crosstalk"},
                   "a calibration file");
  const YAML::Node format = reader.Required(root, "format");
  if (!format.IsScalar() || format.Scalar() != kCalibrationFormat) {
    reader.Fail(format, "format must be '" + std::string(kCalibrationFormat) + "'");
  }
  const YAML::Node version = reader.Required(root, "version");
  const long long v = reader.Integer(version, "version", 1, std::numeric_limits<int>::max());
  if (v > kCalibrationVersion) {
    reader.Fail(version, "version " + std::to_string(v) + " is newer than this vtpipe reads (" +
                             std::to_string(kCalibrationVersion) + ")");
  }
  CalibrationData data;
  data.sensor_id =
      static_cast<std::uint32_t>(reader.Integer(reader.Required(root, "sensor_id"), "sensor_id", 0,
                                                std::numeric_limits<std::uint32_t>::max()));
  data.rows = static_cast<int>(reader.Integer(reader.Required(root, "rows"), "rows", 1, kMaxSide));
  data.cols = static_cast<int>(reader.Integer(reader.Required(root, "cols"), "cols", 1, kMaxSide));
  const auto n = static_cast<std::size_t>(data.taxels());

  data.gain_pa_per_count.assign(n, 1.0);
  if (const YAML::Node gain = root["gain_pa_per_count"]; gain.IsDefined()) {
    data.gain_pa_per_count = reader.PerTaxel(gain, "gain_pa_per_count", data.rows, data.cols);
    for (std::size_t i = 0; i < n; ++i) {
      if (data.gain_pa_per_count[i] == 0) {
        reader.Fail(gain, "gain_pa_per_count of taxel " + std::to_string(i) +
                              " is 0 (list the taxel under 'dead' instead)");
      }
    }
  }
  data.offset_counts.assign(n, 0.0);
  if (const YAML::Node offset = root["offset_counts"]; offset.IsDefined()) {
    data.offset_counts = reader.PerTaxel(offset, "offset_counts", data.rows, data.cols);
  }
  if (const YAML::Node pwl = root["pwl"]; pwl.IsDefined()) {
    if (pwl.IsMap()) {
      data.pwl.emplace_back(reader.Pwl(pwl, "pwl"));
    } else if (pwl.IsSequence()) {
      if (pwl.size() != n) {
        reader.Fail(pwl, "pwl has " + std::to_string(pwl.size()) +
                             " curves, expected rows·cols = " + std::to_string(n) +
                             " (or one map for every taxel)");
      }
      for (std::size_t i = 0; i < n; ++i) {
        if (pwl[i].IsNull()) {
          data.pwl.emplace_back(std::nullopt);
        } else {
          data.pwl.emplace_back(reader.Pwl(pwl[i], "pwl of taxel " + std::to_string(i)));
        }
      }
    } else {
      reader.Fail(pwl, "pwl must be a map (every taxel) or a list of maps (one per taxel)");
    }
  }
  if (const YAML::Node dead = root["dead"]; dead.IsDefined()) {
    if (!dead.IsSequence()) reader.Fail(dead, "dead must be a list of [row, col]");
    std::set<int> indices;
    for (std::size_t k = 0; k < dead.size(); ++k) {
      const YAML::Node t = dead[k];
      if (!t.IsSequence() || t.size() != 2) reader.Fail(t, "dead taxel must be [row, col]");
      const auto r = reader.Integer(t[0], "dead row", 0, data.rows - 1);
      const auto c = reader.Integer(t[1], "dead col", 0, data.cols - 1);
      indices.insert(static_cast<int>(r * data.cols + c));
    }
    data.dead.assign(indices.begin(), indices.end());
  }
  if (const YAML::Node crosstalk = root["crosstalk"]; crosstalk.IsDefined()) {
    ReadCrosstalk(reader, crosstalk, data);
  }
  return data;
}

/// The shortest text that reads back as exactly `v` (to_chars' round-trip guarantee).
template <class T>
std::string Shortest(T v) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

void EmitPerTaxel(YAML::Emitter& out, const std::vector<double>& values, int rows, int cols) {
  if (std::all_of(values.begin(), values.end(), [&](double v) { return v == values[0]; })) {
    out << Shortest(values[0]);
    return;
  }
  out << YAML::BeginSeq;
  for (int r = 0; r < rows; ++r) {
    out << YAML::Flow << YAML::BeginSeq;
    for (int c = 0; c < cols; ++c) out << Shortest(values[static_cast<std::size_t>(r * cols + c)]);
    out << YAML::EndSeq;
  }
  out << YAML::EndSeq;
}

void EmitPwl(YAML::Emitter& out, const PiecewiseLinear& pwl) {
  out << YAML::Flow << YAML::BeginMap;
  for (int k = 0; k < pwl.size(); ++k) {
    out << YAML::Key << Shortest(pwl.xs()[static_cast<std::size_t>(k)]) << YAML::Value
        << Shortest(pwl.ys()[static_cast<std::size_t>(k)]);
  }
  out << YAML::EndMap;
}

bool AllFinite(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

}  // namespace

std::vector<CouplingEntry> KernelEntries(int rows, int cols, bool wrap_columns,
                                         const std::vector<CouplingKernelTap>& taps) {
  std::vector<CouplingEntry> entries;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int i = r * cols + c;
      const std::size_t row_begin = entries.size();
      for (const CouplingKernelTap& tap : taps) {
        const int rr = r + tap.drow;
        int cc = c + tap.dcol;
        if (wrap_columns) cc = (cc % cols + cols) % cols;
        if (rr < 0 || rr >= rows || cc < 0 || cc >= cols || tap.value == 0) continue;
        const int j = rr * cols + cc;
        if (j == i) continue;  // wrapped onto itself: not coupling
        const auto at =
            std::find_if(entries.begin() + static_cast<std::ptrdiff_t>(row_begin), entries.end(),
                         [j](const CouplingEntry& e) { return e.j == j; });
        if (at == entries.end()) {
          entries.push_back({i, j, tap.value});
        } else {
          at->value += tap.value;
        }
      }
    }
  }
  return entries;
}

CouplingMatrix CalibrationData::Coupling() const {
  if (!crosstalk_kernel.empty()) {
    return CouplingMatrix::FromEntries(taxels(), KernelEntries(rows, cols, false, crosstalk_kernel),
                                       /*symmetric=*/false);
  }
  if (!crosstalk_triplets.empty()) {
    return CouplingMatrix::FromEntries(taxels(), crosstalk_triplets, crosstalk_symmetric);
  }
  return CouplingMatrix::Neighbour(rows, cols, crosstalk_ratio);
}

CalibrationData IdentityCalibration(int rows, int cols, std::uint32_t sensor_id) {
  CalibrationData data;
  data.sensor_id = sensor_id;
  data.rows = rows;
  data.cols = cols;
  data.gain_pa_per_count.assign(static_cast<std::size_t>(rows * cols), 1.0);
  data.offset_counts.assign(static_cast<std::size_t>(rows * cols), 0.0);
  return data;
}

CalibrationData ReadCalibrationFile(const std::string& path, const std::string& field) {
  const Reader reader(path, field);
  return ReadDocument(reader, reader.Load());
}

PiecewiseLinear ReadTactileFiltersPwl(const std::string& path, const std::string& field) {
  const Reader reader(path, field);
  const YAML::Node root = reader.Load();
  return reader.Pwl(root, "the piecewise-linear map");
}

void WriteCalibrationFile(const std::string& path, const CalibrationData& data) {
  const auto n = static_cast<std::size_t>(data.taxels());
  const auto fail = [&](const std::string& problem) {
    throw ConfigError("calibration", path + ": cannot write calibration: " + problem);
  };
  if (data.rows < 1 || data.cols < 1) fail("rows and cols must be >= 1");
  if (data.gain_pa_per_count.size() != n || data.offset_counts.size() != n) {
    fail("gain_pa_per_count and offset_counts need rows·cols values");
  }
  if (!data.pwl.empty() && data.pwl.size() != 1 && data.pwl.size() != n) {
    fail("pwl needs 0, 1 or rows·cols curves");
  }
  if (data.pwl.size() == 1 && !data.pwl[0]) fail("a shared pwl cannot be empty");
  if (data.crosstalk_ratio != 0 && !data.crosstalk_triplets.empty()) {
    fail("crosstalk has both a ratio and triplets");
  }
  if (!data.crosstalk_symmetric && data.crosstalk_triplets.empty()) {
    fail("a non-symmetric crosstalk needs triplets");
  }
  if (!data.crosstalk_kernel.empty() &&
      (data.crosstalk_ratio != 0 || !data.crosstalk_triplets.empty())) {
    fail("crosstalk has a kernel and a ratio or triplets");
  }
  if (std::any_of(data.crosstalk_kernel.begin(), data.crosstalk_kernel.end(),
                  [&](const CouplingKernelTap& t) {
                    return !std::isfinite(t.value) || (t.drow == 0 && t.dcol == 0) ||
                           std::abs(t.drow) >= data.rows || std::abs(t.dcol) >= data.cols;
                  })) {
    fail("a crosstalk kernel tap is not finite, is (0, 0) or reaches beyond the array");
  }
  if (!AllFinite(data.gain_pa_per_count) || !AllFinite(data.offset_counts) ||
      !std::isfinite(data.crosstalk_ratio) ||
      std::any_of(data.crosstalk_triplets.begin(), data.crosstalk_triplets.end(),
                  [](const CouplingEntry& e) { return !std::isfinite(e.value); })) {
    fail("a value is not finite");
  }

  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << std::string(kCalibrationFormat);
  out << YAML::Key << "version" << YAML::Value << kCalibrationVersion;
  out << YAML::Key << "sensor_id" << YAML::Value << data.sensor_id;
  out << YAML::Key << "rows" << YAML::Value << data.rows;
  out << YAML::Key << "cols" << YAML::Value << data.cols;
  out << YAML::Key << "gain_pa_per_count" << YAML::Value;
  EmitPerTaxel(out, data.gain_pa_per_count, data.rows, data.cols);
  out << YAML::Key << "offset_counts" << YAML::Value;
  EmitPerTaxel(out, data.offset_counts, data.rows, data.cols);
  if (data.pwl.size() == 1) {
    out << YAML::Key << "pwl" << YAML::Value;
    EmitPwl(out, *data.pwl[0]);
  } else if (!data.pwl.empty()) {
    out << YAML::Key << "pwl" << YAML::Value << YAML::BeginSeq;
    for (const auto& curve : data.pwl) {
      if (curve) {
        EmitPwl(out, *curve);
      } else {
        out << YAML::Null;
      }
    }
    out << YAML::EndSeq;
  }
  if (!data.dead.empty()) {
    out << YAML::Key << "dead" << YAML::Value << YAML::BeginSeq;
    for (int i : data.dead) {
      out << YAML::Flow << YAML::BeginSeq << i / data.cols << i % data.cols << YAML::EndSeq;
    }
    out << YAML::EndSeq;
  }
  if (data.has_crosstalk()) {
    out << YAML::Key << "crosstalk" << YAML::Value << YAML::BeginMap;
    if (!data.crosstalk_kernel.empty()) {
      out << YAML::Key << "kernel" << YAML::Value << YAML::BeginSeq;
      for (const CouplingKernelTap& t : data.crosstalk_kernel) {
        out << YAML::Flow << YAML::BeginSeq << t.drow << t.dcol << Shortest(t.value)
            << YAML::EndSeq;
      }
      out << YAML::EndSeq;
    } else if (data.crosstalk_triplets.empty()) {
      out << YAML::Key << "ratio" << YAML::Value << Shortest(data.crosstalk_ratio);
    } else {
      if (!data.crosstalk_symmetric) out << YAML::Key << "symmetric" << YAML::Value << false;
      out << YAML::Key << "triplets" << YAML::Value << YAML::BeginSeq;
      for (const CouplingEntry& e : data.crosstalk_triplets) {
        out << YAML::Flow << YAML::BeginSeq << e.i << e.j << Shortest(e.value) << YAML::EndSeq;
      }
      out << YAML::EndSeq;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  if (!out.good()) fail(out.GetLastError());

  std::ofstream file(path);
  file << "# vtpipe taxel calibration (stages/tactile/calibration_file.h)\n" << out.c_str() << "\n";
  file.close();
  if (!file) fail("the file cannot be written");
}

}  // namespace vtp
