#include "stages/vision/camera_model.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include <Eigen/LU>
#include <opencv2/core.hpp>

#include "pipeline/config_error.h"
#include "stages/vision/ros_camera_info.h"

namespace vtp {

bool CameraModel::valid() const {
  return std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0 && std::isfinite(cx) &&
         std::isfinite(cy);
}

bool CameraModel::has_distortion() const {
  for (double d : distortion) {
    if (d != 0) return true;
  }
  return false;
}

CameraModel CameraModel::Pinhole(int width, int height, double f_px, std::string_view name) {
  CameraModel m;
  m.name.assign(name);
  m.width = width;
  m.height = height;
  m.fx = m.fy = f_px;
  m.cx = (width - 1) * 0.5;
  m.cy = (height - 1) * 0.5;
  return m;
}

Eigen::Vector2d CameraModel::Distort(const Eigen::Vector2d& xy) const {
  const double x = xy.x(), y = xy.y();
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3],
               k3 = distortion[4];
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

Eigen::Vector2d CameraModel::Undistort(const Eigen::Vector2d& xy_distorted) const {
  if (!has_distortion()) return xy_distorted;
  // Fixed point x = (x_d − tangential(x)) / radial(x); converges for any sane lens.
  // Newton polish afterwards makes it exact to ~1e-12 even near the image corners.
  Eigen::Vector2d xy = xy_distorted;
  const double k1 = distortion[0], k2 = distortion[1], p1 = distortion[2], p2 = distortion[3],
               k3 = distortion[4];
  for (int i = 0; i < 20; ++i) {
    const double x = xy.x(), y = xy.y();
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dx = 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
    const double dy = p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
    xy = {(xy_distorted.x() - dx) / radial, (xy_distorted.y() - dy) / radial};
  }
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector2d residual = Distort(xy) - xy_distorted;
    const double h = 1e-7;
    Eigen::Matrix2d jacobian;
    jacobian.col(0) =
        (Distort(xy + Eigen::Vector2d(h, 0)) - Distort(xy - Eigen::Vector2d(h, 0))) / (2 * h);
    jacobian.col(1) =
        (Distort(xy + Eigen::Vector2d(0, h)) - Distort(xy - Eigen::Vector2d(0, h))) / (2 * h);
    xy -= jacobian.partialPivLu().solve(residual);
  }
  return xy;
}

bool CameraModel::Project(const Eigen::Vector3d& p_C, Eigen::Vector2d* uv) const {
  if (!(p_C.z() > 0)) return false;
  *uv = Project(p_C);
  return true;
}

Eigen::Vector2d CameraModel::Project(const Eigen::Vector3d& p_C) const {
  const Eigen::Vector2d d = Distort({p_C.x() / p_C.z(), p_C.y() / p_C.z()});
  return {fx * d.x() + skew * d.y() + cx, fy * d.y() + cy};
}

Eigen::Vector2d CameraModel::PixelToNormalized(const Eigen::Vector2d& uv) const {
  const double yd = (uv.y() - cy) / fy;
  const double xd = (uv.x() - cx - skew * yd) / fx;
  return Undistort({xd, yd});
}

Eigen::Matrix<double, 2, 3> CameraModel::ProjectionJacobian(const Eigen::Vector3d& p_C) const {
  const double z = p_C.z(), inv_z = 1 / z;
  Eigen::Matrix<double, 2, 3> j;
  j << fx * inv_z, skew * inv_z, -(fx * p_C.x() + skew * p_C.y()) * inv_z * inv_z, 0, fy * inv_z,
      -fy * p_C.y() * inv_z * inv_z;
  return j;
}

Eigen::Matrix3d CameraModel::K() const {
  Eigen::Matrix3d k;
  k << fx, skew, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

cv::Mat CameraModel::CameraMatrix() const {
  return (cv::Mat_<double>(3, 3) << fx, skew, cx, 0, fy, cy, 0, 0, 1);
}

cv::Mat CameraModel::DistortionCoefficients() const {
  return (cv::Mat_<double>(1, 5) << distortion[0], distortion[1], distortion[2], distortion[3],
          distortion[4]);
}

namespace {

[[noreturn]] void Fail(const std::string& path, const std::string& key, const std::string& what) {
  throw ConfigError(
      key, "camera file " + path + (key.empty() ? "" : ": key '" + key + "'") + ": " + what);
}

cv::Mat ReadMatrix(const cv::FileStorage& fs, const std::string& path, const std::string& key) {
  const cv::FileNode node = fs[key];
  if (node.empty() || node.isNone()) Fail(path, key, "missing");
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception& e) {
    Fail(path, key, std::string("not an opencv-matrix (") + e.what() + ")");
  }
  if (m.empty()) Fail(path, key, "not an opencv-matrix (rows, cols, dt, data)");
  m.convertTo(m, CV_64F);
  for (int i = 0; i < static_cast<int>(m.total()); ++i) {
    if (!std::isfinite(m.at<double>(i))) Fail(path, key, "holds a non-finite value");
  }
  return m;
}

int ReadOptionalInt(const cv::FileStorage& fs, const std::string& path, const std::string& key) {
  const cv::FileNode node = fs[key];
  if (node.empty() || node.isNone()) return 0;
  if (!node.isInt() && !node.isReal()) Fail(path, key, "must be a number");
  const double v = static_cast<double>(node);
  if (v < 1 || v > 100000 || v != std::floor(v)) Fail(path, key, "must be a positive integer");
  return static_cast<int>(v);
}

}  // namespace

CameraModel LoadCameraModel(const std::string& path, std::string_view name) {
  if (!std::filesystem::is_regular_file(path)) Fail(path, "", "no such file");
  if (IsRosCameraInfo(path)) return LoadRosCameraInfo(path, name);
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::READ);
  } catch (const cv::Exception& e) {
    Fail(path, "", std::string("cannot be parsed (") + e.what() + ")");
  }
  if (!fs.isOpened()) Fail(path, "", "cannot be opened or parsed by cv::FileStorage");

  CameraModel model;
  model.name.assign(name.empty() ? std::filesystem::path(path).stem().string() : std::string(name));
  const cv::Mat k = ReadMatrix(fs, path, "camera_matrix");
  if (k.rows != 3 || k.cols != 3) {
    Fail(path, "camera_matrix",
         "must be 3x3, got " + std::to_string(k.rows) + "x" + std::to_string(k.cols));
  }
  if (k.at<double>(1, 0) != 0 || k.at<double>(2, 0) != 0 || k.at<double>(2, 1) != 0 ||
      std::abs(k.at<double>(2, 2) - 1) > 1e-9) {
    Fail(path, "camera_matrix", "must be [fx s cx; 0 fy cy; 0 0 1]");
  }
  model.fx = k.at<double>(0, 0);
  model.skew = k.at<double>(0, 1);
  model.cx = k.at<double>(0, 2);
  model.fy = k.at<double>(1, 1);
  model.cy = k.at<double>(1, 2);
  if (!model.valid()) Fail(path, "camera_matrix", "focal lengths must be positive");

  const cv::FileNode dist_node = fs["distortion_coefficients"];
  if (!dist_node.empty() && !dist_node.isNone()) {
    const cv::Mat d = ReadMatrix(fs, path, "distortion_coefficients");
    const int n = static_cast<int>(d.total());
    if ((d.rows != 1 && d.cols != 1) || (n != 4 && n != 5 && n != 8 && n != 12 && n != 14)) {
      Fail(path, "distortion_coefficients",
           "must be a vector of 4, 5, 8, 12 or 14 values, got " + std::to_string(d.rows) + "x" +
               std::to_string(d.cols));
    }
    for (int i = 0; i < n; ++i) {
      if (i < 5) {
        model.distortion[static_cast<std::size_t>(i)] = d.at<double>(i);
      } else if (d.at<double>(i) != 0) {
        Fail(path, "distortion_coefficients",
             "coefficient " + std::to_string(i) +
                 " is non-zero: only k1, k2, p1, p2, k3 are supported (no rational, thin-prism "
                 "or tilt model)");
      }
    }
  }
  model.width = ReadOptionalInt(fs, path, "image_width");
  model.height = ReadOptionalInt(fs, path, "image_height");
  return model;
}

void SaveCameraModel(const CameraModel& model, const std::string& path) {
  cv::FileStorage fs;
  try {
    fs.open(path, cv::FileStorage::WRITE);
  } catch (const cv::Exception& e) {
    Fail(path, "", std::string("cannot be written (") + e.what() + ")");
  }
  if (!fs.isOpened()) Fail(path, "", "cannot be opened for writing");
  if (model.width > 0) fs << "image_width" << model.width;
  if (model.height > 0) fs << "image_height" << model.height;
  fs << "camera_matrix" << model.CameraMatrix();
  fs << "distortion_coefficients" << model.DistortionCoefficients().t();
}

}  // namespace vtp
