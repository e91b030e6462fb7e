// ROS camera_info YAML (camera_calibration's output) through LoadCameraModel: told apart
// from OpenCV FileStorage files by content, the same numbers as the OpenCV file of the
// same calibration, clear errors naming file and field for malformed ones.
#include "stages/vision/ros_camera_info.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "pipeline/config_error.h"
#include "stages/vision/camera_model.h"
#include "tests/testing/temp_path.h"

namespace vtp {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = testing::TempPath(name);
  std::ofstream(path) << text;
  return path;
}

// What camera_calibration's cameracalibrator.py writes (ost.yaml), the tutorial
// calibration's numbers (../shared/data/aruco-tutorial/tutorial_camera_params.yml).
std::string RosFile(const std::string& distortion_model = "plumb_bob",
                    const std::string& distortion =
                        "rows: 1\n  cols: 5\n  data: [0.0995485, "
                        "-0.206384, 0.00754589, 0.00336531, 0]",
                    const std::string& camera_matrix =
                        "rows: 3\n  cols: 3\n  data: [628.158, 0, "
                        "324.099, 0, 628.156, 260.908, 0, 0, 1]",
                    const std::string& projection =
                        "rows: 3\n  cols: 4\n  data: [630.1, 0, 325.2, 0, 0, 631.4, 261.7, 0, 0, "
                        "0, 1, 0]") {
  return "image_width: 640\nimage_height: 480\ncamera_name: tutorial_cam\ncamera_matrix:\n  " +
         camera_matrix + "\ndistortion_model: " + distortion_model +
         "\ndistortion_coefficients:\n  " + distortion +
         "\nrectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
         "projection_matrix:\n  " +
         projection + "\n";
}

ConfigError LoadError(const std::string& path) {
  try {
    LoadCameraModel(path);
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << path << " loaded";
  return ConfigError("", "");
}

void ExpectError(const std::string& name, const std::string& text, const std::string& field,
                 const std::string& words) {
  const std::string path = Write(name, text);
  const ConfigError e = LoadError(path);
  EXPECT_EQ(e.field(), field) << e.what();
  EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
}

TEST(RosCameraInfo, LoadsCameraCalibrationOutput) {
  const std::string path = Write("ost.yaml", RosFile());
  EXPECT_TRUE(IsRosCameraInfo(path));
  const CameraModel m = LoadCameraModel(path);
  EXPECT_EQ(m.name.view(), "tutorial_cam");
  EXPECT_EQ(m.width, 640);
  EXPECT_EQ(m.height, 480);
  EXPECT_DOUBLE_EQ(m.fx, 628.158);
  EXPECT_DOUBLE_EQ(m.fy, 628.156);
  EXPECT_DOUBLE_EQ(m.cx, 324.099);
  EXPECT_DOUBLE_EQ(m.cy, 260.908);
  EXPECT_DOUBLE_EQ(m.skew, 0);
  const std::array<double, 5> d{0.0995485, -0.206384, 0.00754589, 0.00336531, 0};
  EXPECT_EQ(m.distortion, d);
  EXPECT_EQ(LoadCameraModel(path, "left").name.view(), "left");
}

TEST(RosCameraInfo, SameModelAsTheOpenCvFileOfTheSameCalibration) {
  const CameraModel ros = LoadCameraModel(Write("same_ros.yaml", RosFile()));
  const std::string opencv_path = testing::TempPath("same_opencv.yml");
  SaveCameraModel(ros, opencv_path);
  EXPECT_FALSE(IsRosCameraInfo(opencv_path));
  const CameraModel opencv = LoadCameraModel(opencv_path);
  EXPECT_DOUBLE_EQ(opencv.fx, ros.fx);
  EXPECT_DOUBLE_EQ(opencv.cy, ros.cy);
  EXPECT_EQ(opencv.distortion, ros.distortion);
  EXPECT_EQ(opencv.width, ros.width);
  const Eigen::Vector3d p(0.1, -0.05, 0.6);
  EXPECT_NEAR((opencv.Project(p) - ros.Project(p)).norm(), 0, 1e-12);
}

TEST(RosCameraInfo, RationalPolynomialWithZeroHighOrderTermsAndNoCameraName) {
  std::string text = RosFile("rational_polynomial",
                             "rows: 1\n  cols: 8\n  data: [-0.1, 0.02, 0.001, -0.002, 0.003, 0, "
                             "0, 0]");
  text.erase(text.find("camera_name: tutorial_cam\n"), 26);
  const std::string path = Write("wrist_cam.yaml", text);
  const CameraModel m = LoadCameraModel(path);
  const std::string stem = std::filesystem::path(path).stem().string();
  EXPECT_EQ(m.name.view(), stem.substr(0, 31));  // the file's stem
  EXPECT_DOUBLE_EQ(m.distortion[0], -0.1);
  EXPECT_DOUBLE_EQ(m.distortion[4], 0.003);
}

TEST(RosCameraInfo, MalformedFilesNameTheFileAndTheField) {
  ExpectError("k_rows.yaml",
              RosFile("plumb_bob", "rows: 1\n  cols: 5\n  data: [0, 0, 0, 0, 0]",
                      "rows: 2\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0]"),
              "camera_matrix", "must be 3x3, got rows 2, cols 3");
  ExpectError("k_count.yaml",
              RosFile("plumb_bob", "rows: 1\n  cols: 5\n  data: [0, 0, 0, 0, 0]",
                      "rows: 3\n  cols: 3\n  data: [600, 0, 320, 0, 600, 240, 0, 0]"),
              "camera_matrix.data", "holds 8 values, rows x cols = 9");
  ExpectError("k_text.yaml",
              RosFile("plumb_bob", "rows: 1\n  cols: 5\n  data: [0, 0, 0, 0, 0]",
                      "rows: 3\n  cols: 3\n  data: [600, 0, cx, 0, 600, 240, 0, 0, 1]"),
              "camera_matrix.data", "value 2 is not a number ('cx')");
  ExpectError("k_negative.yaml",
              RosFile("plumb_bob", "rows: 1\n  cols: 5\n  data: [0, 0, 0, 0, 0]",
                      "rows: 3\n  cols: 3\n  data: [-600, 0, 320, 0, 600, 240, 0, 0, 1]"),
              "camera_matrix.data", "must be positive");
  ExpectError("fisheye.yaml",
              RosFile("equidistant", "rows: 1\n  cols: 4\n  data: [0.1, 0.01, 0, 0]"),
              "distortion_model", "'equidistant' is not supported");
  ExpectError("unknown_model.yaml", RosFile("brown_conrady"), "distortion_model",
              "'brown_conrady' is not supported");
  ExpectError("d_count.yaml", RosFile("plumb_bob", "rows: 1\n  cols: 3\n  data: [0.1, 0, 0]"),
              "distortion_coefficients", "plumb_bob takes 5 coefficients, got 3");
  ExpectError("d_rows.yaml", RosFile("plumb_bob", "rows: 5\n  cols: 1\n  data: [0.1, 0, 0, 0, 0]"),
              "distortion_coefficients", "must be 1xn, got rows 5, cols 1");
  ExpectError("d_text.yaml",
              RosFile("plumb_bob", "rows: 1\n  cols: 5\n  data: [0.1, [0], 0, 0, 0]"),
              "distortion_coefficients.data", "value 1 is not a number");
  ExpectError(
      "rational_k4.yaml",
      RosFile("rational_polynomial", "rows: 1\n  cols: 8\n  data: [0.1, 0, 0, 0, 0, 0.5, 0, 0]"),
      "distortion_coefficients.data", "coefficient 5");
  ExpectError("p_cols.yaml",
              RosFile("plumb_bob", "rows: 1\n  cols: 5\n  data: [0, 0, 0, 0, 0]",
                      "rows: 3\n  cols: 3\n  data: [600, 0, 320, 0, 600, 240, 0, 0, 1]",
                      "rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]"),
              "projection_matrix", "must be 3x4");
  ExpectError("rows_text.yaml",
              RosFile("plumb_bob", "rows: one\n  cols: 5\n  data: [0, 0, 0, 0, 0]"),
              "distortion_coefficients.rows", "must be a positive integer");
  ExpectError("no_k.yaml", "camera_name: x\ndistortion_model: plumb_bob\n", "camera_matrix",
              "missing");
  ExpectError("width.yaml", "image_width: wide\n" + RosFile(), "image_width",
              "must be a positive integer");
}

TEST(RosCameraInfo, BrokenYamlIsNotTakenForCameraInfo) {
  const std::string broken = Write("broken.yaml", "camera_name: [x\n");
  EXPECT_FALSE(IsRosCameraInfo(broken));
  const ConfigError e = LoadError(broken);  // OpenCV's reader then reports it
  EXPECT_NE(std::string(e.what()).find(broken), std::string::npos) << e.what();
  EXPECT_THROW(LoadRosCameraInfo(broken), ConfigError);
}

}  // namespace
}  // namespace vtp
