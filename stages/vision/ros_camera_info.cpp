#include "stages/vision/ros_camera_info.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "pipeline/config_error.h"

namespace vtp {

namespace {

[[noreturn]] void Fail(const std::string& path, const std::string& field, const std::string& what) {
  throw ConfigError(field, "camera_info file " + path +
                               (field.empty() ? "" : ": field '" + field + "'") + ": " + what);
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

bool LooksLikeOpenCvStorage(const std::string& text) {
  const std::size_t start = text.find_first_not_of(" \t\r\n");
  if (start == std::string::npos) return false;
  return text.compare(start, 9, "%YAML:1.0") == 0 || text[start] == '<' || text[start] == '{';
}

struct Matrix {
  int rows = 0, cols = 0;
  std::vector<double> data;
};

int ReadCount(const YAML::Node& node, const std::string& path, const std::string& field) {
  if (!node) Fail(path, field, "missing");
  try {
    const int n = node.as<int>();
    if (n < 1) Fail(path, field, "must be a positive integer, got " + node.as<std::string>());
    return n;
  } catch (const YAML::Exception&) {
    Fail(path, field, "must be a positive integer");
  }
}

Matrix ReadMatrix(const YAML::Node& root, const std::string& path, const std::string& key, int rows,
                  int cols) {
  const YAML::Node node = root[key];
  if (!node) Fail(path, key, "missing");
  if (!node.IsMap()) Fail(path, key, "must be a map {rows, cols, data}");
  Matrix m;
  m.rows = ReadCount(node["rows"], path, key + ".rows");
  m.cols = ReadCount(node["cols"], path, key + ".cols");
  if ((rows > 0 && m.rows != rows) || (cols > 0 && m.cols != cols)) {
    Fail(path, key,
         "must be " + (rows > 0 ? std::to_string(rows) : std::string("n")) + "x" +
             (cols > 0 ? std::to_string(cols) : std::string("n")) + ", got rows " +
             std::to_string(m.rows) + ", cols " + std::to_string(m.cols));
  }
  const YAML::Node data = node["data"];
  const std::string data_field = key + ".data";
  if (!data) Fail(path, data_field, "missing");
  if (!data.IsSequence()) Fail(path, data_field, "must be a list of numbers");
  if (data.size() != static_cast<std::size_t>(m.rows * m.cols)) {
    Fail(path, data_field,
         "holds " + std::to_string(data.size()) +
             " values, rows x cols = " + std::to_string(m.rows * m.cols));
  }
  for (std::size_t i = 0; i < data.size(); ++i) {
    double v = 0;
    try {
      v = data[i].as<double>();
    } catch (const YAML::Exception&) {
      Fail(path, data_field,
           "value " + std::to_string(i) + " is not a number" +
               (data[i].IsScalar() ? " ('" + data[i].Scalar() + "')" : ""));
    }
    if (!std::isfinite(v)) Fail(path, data_field, "value " + std::to_string(i) + " is not finite");
    m.data.push_back(v);
  }
  return m;
}

int ReadOptionalSize(const YAML::Node& root, const std::string& path, const std::string& key) {
  if (!root[key]) return 0;
  return ReadCount(root[key], path, key);
}

YAML::Node Parse(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) Fail(path, "", "no such file");
  try {
    YAML::Node root = YAML::LoadFile(path);
    if (!root.IsMap()) Fail(path, "", "not a YAML map of camera_info fields");
    return root;
  } catch (const YAML::Exception& e) {
    Fail(path, "", std::string("cannot be parsed as YAML (") + e.what() + ")");
  }
}

}  // namespace

bool IsRosCameraInfo(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) return false;
  if (LooksLikeOpenCvStorage(ReadText(path))) return false;
  try {
    const YAML::Node root = YAML::LoadFile(path);
    if (!root.IsMap()) return false;
    if (root["distortion_model"] || root["projection_matrix"] || root["camera_name"]) return true;
    const YAML::Node k = root["camera_matrix"];
    return k && k.IsMap() && k["data"] && !k["dt"];
  } catch (const YAML::Exception&) {
    return false;
  }
}

CameraModel LoadRosCameraInfo(const std::string& path, std::string_view name) {
  const YAML::Node root = Parse(path);
  CameraModel model;
  std::string camera_name;
  if (root["camera_name"]) {
    if (!root["camera_name"].IsScalar()) Fail(path, "camera_name", "must be a string");
    camera_name = root["camera_name"].Scalar();
  }
  if (!name.empty()) {
    model.name.assign(name);
  } else {
    model.name.assign(camera_name.empty() ? std::filesystem::path(path).stem().string()
                                          : camera_name);
  }
  model.width = ReadOptionalSize(root, path, "image_width");
  model.height = ReadOptionalSize(root, path, "image_height");

  const Matrix k = ReadMatrix(root, path, "camera_matrix", 3, 3);
  const std::vector<double>& K = k.data;
  if (K[3] != 0 || K[6] != 0 || K[7] != 0 || std::abs(K[8] - 1) > 1e-9) {
    Fail(path, "camera_matrix.data", "must be [fx s cx, 0 fy cy, 0 0 1] (row-major)");
  }
  model.fx = K[0];
  model.skew = K[1];
  model.cx = K[2];
  model.fy = K[4];
  model.cy = K[5];
  if (!model.valid()) Fail(path, "camera_matrix.data", "focal lengths fx, fy must be positive");

  std::string distortion_model = "plumb_bob";
  if (root["distortion_model"]) {
    if (!root["distortion_model"].IsScalar()) Fail(path, "distortion_model", "must be a string");
    distortion_model = root["distortion_model"].Scalar();
  }
  if (distortion_model != "plumb_bob" && distortion_model != "rational_polynomial") {
    Fail(path, "distortion_model",
         "'" + distortion_model +
             "' is not supported: plumb_bob or rational_polynomial (with k4 = k5 = k6 = 0); "
             "equidistant (fisheye) has no CameraModel");
  }
  if (root["distortion_coefficients"]) {
    const Matrix d = ReadMatrix(root, path, "distortion_coefficients", 1, 0);
    const std::size_t n = d.data.size();
    const bool plumb_bob = distortion_model == "plumb_bob";
    if ((plumb_bob && n != 5 && n != 4) || (!plumb_bob && n != 8)) {
      Fail(path, "distortion_coefficients",
           distortion_model + " takes " + (plumb_bob ? "5" : "8") + " coefficients, got " +
               std::to_string(n));
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (i < 5) {
        model.distortion[i] = d.data[i];
      } else if (d.data[i] != 0) {
        Fail(path, "distortion_coefficients.data",
             "coefficient " + std::to_string(i) +
                 " (k4..k6 of rational_polynomial) is non-zero: only k1, k2, p1, p2, k3 are "
                 "supported");
      }
    }
  }
  if (root["rectification_matrix"]) ReadMatrix(root, path, "rectification_matrix", 3, 3);
  if (root["projection_matrix"]) ReadMatrix(root, path, "projection_matrix", 3, 4);
  return model;
}

}  // namespace vtp
