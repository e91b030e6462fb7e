// CameraModel: OpenCV calibration YAML in and out, projection against cv::projectPoints,
// clear errors for bad files.
#include "stages/vision/camera_model.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include <opencv2/calib3d.hpp>

#include "pipeline/config_error.h"
#include "tests/testing/temp_path.h"

namespace vtp {
namespace {

const char kTutorialCamera[] = "../shared/data/aruco-tutorial/tutorial_camera_params.yml";

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = testing::TempPath(name);
  std::ofstream(path) << text;
  return path;
}

/// The ConfigError message of loading `path` (fails the test if it loads).
ConfigError LoadError(const std::string& path) {
  try {
    LoadCameraModel(path);
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << path << " loaded";
  return ConfigError("", "");
}

TEST(CameraModel, LoadsTheTutorialCalibration) {
  if (!std::filesystem::exists(kTutorialCamera)) GTEST_SKIP() << kTutorialCamera << " is absent";
  const CameraModel m = LoadCameraModel(kTutorialCamera);
  EXPECT_EQ(m.name.view(), "tutorial_camera_params");
  EXPECT_DOUBLE_EQ(m.fx, 628.158);
  EXPECT_DOUBLE_EQ(m.fy, 628.156);
  EXPECT_DOUBLE_EQ(m.cx, 324.099);
  EXPECT_DOUBLE_EQ(m.cy, 260.908);
  EXPECT_DOUBLE_EQ(m.distortion[0], 0.0995485);
  EXPECT_DOUBLE_EQ(m.distortion[1], -0.206384);
  EXPECT_DOUBLE_EQ(m.distortion[2], 0.00754589);
  EXPECT_DOUBLE_EQ(m.distortion[3], 0.00336531);
  EXPECT_DOUBLE_EQ(m.distortion[4], 0);
  EXPECT_EQ(m.width, 0);  // the file does not say
}

TEST(CameraModel, ProjectsLikeOpenCvWithDistortion) {
  CameraModel m = CameraModel::Pinhole(640, 480, 600);
  m.distortion = {0.0995485, -0.206384, 0.00754589, 0.00336531, 0.01};
  // skew stays 0: cv::projectPoints ignores camera_matrix(0, 1).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> xy(-0.25, 0.25), z(0.5, 2.0);  // inside the image
  std::vector<cv::Point3d> points;
  for (int i = 0; i < 200; ++i) points.emplace_back(xy(rng), xy(rng), z(rng));
  std::vector<cv::Point2d> expected;
  cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), m.CameraMatrix(),
                    m.DistortionCoefficients(), expected);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d uv = m.Project(Eigen::Vector3d(points[i].x, points[i].y, points[i].z));
    EXPECT_NEAR(uv.x(), expected[i].x, 1e-6);
    EXPECT_NEAR(uv.y(), expected[i].y, 1e-6);
    // And back: the pixel's ray passes through the point.
    const Eigen::Vector2d n = m.PixelToNormalized(uv);
    EXPECT_NEAR(n.x(), points[i].x / points[i].z, 1e-9);
    EXPECT_NEAR(n.y(), points[i].y / points[i].z, 1e-9);
  }
  Eigen::Vector2d uv;
  EXPECT_FALSE(m.Project(Eigen::Vector3d(0, 0, -1), &uv));
}

TEST(CameraModel, ProjectionJacobianMatchesFiniteDifferences) {
  const CameraModel m = CameraModel::Pinhole(640, 480, 600);
  const Eigen::Vector3d p(0.05, -0.03, 0.6);
  const Eigen::Matrix<double, 2, 3> j = m.ProjectionJacobian(p);
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(k) = 1e-6;
    const Eigen::Vector2d numeric = (m.Project(p + d) - m.Project(p - d)) / 2e-6;
    EXPECT_NEAR((j.col(k) - numeric).norm(), 0, 1e-4);
  }
}

TEST(CameraModel, SavesAndLoadsBack) {
  CameraModel m = CameraModel::Pinhole(1280, 720, 900.5, "left");
  m.distortion = {0.1, -0.2, 0.001, 0.002, 0.05};
  const std::string path = testing::TempPath("camera.yml");
  SaveCameraModel(m, path);
  const CameraModel back = LoadCameraModel(path, "left");
  EXPECT_EQ(back.name.view(), "left");
  EXPECT_EQ(back.width, 1280);
  EXPECT_EQ(back.height, 720);
  EXPECT_DOUBLE_EQ(back.fx, m.fx);
  EXPECT_DOUBLE_EQ(back.cy, m.cy);
  EXPECT_EQ(back.distortion, m.distortion);
}

TEST(CameraModel, BadFilesNameTheFileAndTheKey) {
  const std::string missing = testing::TempPath("nope.yml");
  ConfigError e = LoadError(missing);
  EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos) << e.what();

  const std::string garbage = Write("garbage.yml", "%YAML:1.0\ncamera_matrix: [1, 2\n");
  e = LoadError(garbage);
  EXPECT_NE(std::string(e.what()).find(garbage), std::string::npos) << e.what();

  const std::string no_k = Write("no_k.yml", "%YAML:1.0\nimage_width: 640\n");
  e = LoadError(no_k);
  EXPECT_EQ(e.field(), "camera_matrix");
  EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find(no_k), std::string::npos) << e.what();

  const std::string bad_shape = Write("shape.yml",
                                      "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n  rows: 2\n"
                                      "  cols: 2\n  dt: d\n  data: [1, 0, 0, 1]\n");
  e = LoadError(bad_shape);
  EXPECT_EQ(e.field(), "camera_matrix");
  EXPECT_NE(std::string(e.what()).find("3x3"), std::string::npos) << e.what();

  const std::string k =
      "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
      "  data: [600, 0, 320, 0, 600, 240, 0, 0, 1]\n";
  const std::string bad_dist =
      Write("dist.yml", k + "distortion_coefficients: !!opencv-matrix\n"
                            "  rows: 3\n  cols: 1\n  dt: d\n  data: [0.1, 0, 0]\n");
  e = LoadError(bad_dist);
  EXPECT_EQ(e.field(), "distortion_coefficients");

  const std::string rational =
      Write("rational.yml", k + "distortion_coefficients: !!opencv-matrix\n  rows: 8\n  cols: 1\n"
                                "  dt: d\n  data: [0.1, 0, 0, 0, 0, 0.3, 0, 0]\n");
  e = LoadError(rational);
  EXPECT_EQ(e.field(), "distortion_coefficients");
  EXPECT_NE(std::string(e.what()).find("only k1, k2, p1, p2, k3"), std::string::npos) << e.what();

  const std::string negative_f =
      Write("negative.yml",
            "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n  rows: 3\n"
            "  cols: 3\n  dt: d\n  data: [-600, 0, 320, 0, 600, 240, 0, 0, 1]\n");
  EXPECT_EQ(LoadError(negative_f).field(), "camera_matrix");

  const std::string bad_width = Write("width.yml", k + "image_width: -3\n");
  EXPECT_EQ(LoadError(bad_width).field(), "image_width");

  // No distortion key: an ideal pinhole.
  const CameraModel pinhole = LoadCameraModel(Write("pinhole.yml", k));
  EXPECT_FALSE(pinhole.has_distortion());
}

}  // namespace
}  // namespace vtp
