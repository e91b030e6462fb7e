// PlantCamera: the object's patch is drawn where the plant puts the object, the
// fingertip patches where the tool carries them, in both cameras of the stereo pair.

#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "pipeline/config_error.h"
#include "stages/camera_sim/plant_camera.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

PlantCameraParams Params() {
  PlantCameraParams p;
  p.every = 2;
  p.camera_xyz_m = "-0.3 0 0.25";
  p.camera_quat_wxyz = "0.371748 -0.601501 0.601501 -0.371748";  // looks at (0, 0, 0.1)
  p.camera.stereo = true;
  p.camera.supersample = 1;
  p.camera.marker_x_m = 1.0;  // out of view
  p.camera.patches[0].name = "target";
  p.camera.patches[0].trajectory.x_m = 0;  // the default slot 1 sits 6 cm along x
  p.camera.patches[0].trajectory.z_m = 0.05;
  p.camera.patches[1].name = "finger";
  p.camera.patches[1].attach = "camera";
  p.camera.patches[1].trajectory.y_m = 0.025;
  return p;
}

const CameraTruth::Patch* Find(const CameraTruth& t, std::string_view name) {
  for (int i = 0; i < t.patch_count; ++i) {
    if (t.patches[static_cast<std::size_t>(i)].name.view() == name) {
      return &t.patches[static_cast<std::size_t>(i)];
    }
  }
  return nullptr;
}

TEST(PlantCamera, DrawsTheObjectAndTheToolWhereThePlantPutsThem) {
  const PlantCameraParams p = Params();
  PlantCamera camera(p);
  testing::StageHarness h(camera);
  h.Watch<CameraFrame>("frames");
  h.Watch<CameraFrame>("frames_right");
  h.Watch<CameraTruth>("truth");
  h.Watch<CameraTruth>("truth_right");
  PlantTruth t;
  t.X_WO.translation_m = Eigen::Vector3d(0.01, 0.02, 0.05);
  t.X_WT.translation_m = Eigen::Vector3d(-0.05, 0, 0.14);
  h.Feed("truth", t, 0);
  h.Feed("truth", t, 4'000'000);  // every 2nd step: not rendered
  h.ProcessAll();
  const auto frames = h.Drain<CameraFrame>("frames");
  const auto truth = h.Drain<CameraTruth>("truth");
  const auto truth_right = h.Drain<CameraTruth>("truth_right");
  ASSERT_EQ(frames.size(), 1u);
  ASSERT_EQ(truth.size(), 1u);
  ASSERT_EQ(truth_right.size(), 1u);
  EXPECT_EQ(h.Drain<CameraFrame>("frames_right").size(), 1u);

  const Eigen::Isometry3d X_WC = p.X_WC();
  const CameraModel& model = frames[0].payload.intrinsics;
  const Eigen::Vector3d target_W(0.01, 0.02, 0.10);  // X_WO · (0, 0, 0.05)
  const Eigen::Vector3d finger_W(-0.05, 0.025, 0.14);
  const CameraTruth::Patch* target = Find(truth[0].payload, "target");
  const CameraTruth::Patch* finger = Find(truth[0].payload, "finger");
  ASSERT_NE(target, nullptr);
  ASSERT_NE(finger, nullptr);
  EXPECT_LT((target->center_px - model.Project(X_WC.inverse() * target_W)).norm(), 1e-6);
  EXPECT_LT((finger->center_px - model.Project(X_WC.inverse() * finger_W)).norm(), 1e-6);
  // The target is drawn: its centre pixel differs from the uniform background.
  const cv::Mat image = frames[0].payload.image.View();
  const cv::Point c(static_cast<int>(std::lround(target->center_px.x())),
                    static_cast<int>(std::lround(target->center_px.y())));
  cv::Scalar mean, stddev;
  cv::meanStdDev(image(cv::Rect(c.x - 5, c.y - 5, 11, 11)), mean, stddev);
  EXPECT_GT(stddev[0], 5.0);  // textured, not background
}

TEST(PlantCamera, BadParametersNameTheField) {
  PlantCameraParams p = Params();
  p.every = 0;
  try {
    PlantCamera camera(p);
    FAIL() << "every = 0 accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "every");
  }
  p = Params();
  p.camera_quat_wxyz = "2 0 0 0";
  try {
    PlantCamera camera(p);
    FAIL() << "a non-unit quaternion accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "camera_quat_wxyz");
  }
}

}  // namespace
}  // namespace vtp
