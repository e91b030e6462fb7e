// `vtpipe markers` and graphs/marker_pose.yaml as a user runs them: exit status, stdout,
// stderr of a child process.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pipeline/params.h"
#include "stages/camera_sim/camera_sim_model.h"
#include "stages/vision/camera_model.h"
#include "tests/testing/temp_path.h"

#ifndef VTPIPE_BINARY
#error "VTPIPE_BINARY must name the vtpipe executable"
#endif

namespace vtp {
namespace {

struct Result {
  int status = -1;
  std::string out, err;
};

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Result Vtpipe(const std::string& args) {
  const std::string out = testing::TempPath("out.txt"), err = testing::TempPath("err.txt");
  const int raw =
      std::system((std::string(VTPIPE_BINARY) + " " + args + " >" + out + " 2>" + err).c_str());
  Result r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = Read(out);
  r.err = Read(err);
  return r;
}

int Lines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

/// One CameraSim frame as a PNG and its camera as OpenCV YAML; returns the true X_CM.
/// `small_tag_m` > 0 adds a second tag, id 3, of that side beside the first.
Eigen::Isometry3d WriteSimImage(const std::string& image, const std::string& camera,
                                double small_tag_m = 0) {
  CameraSimParams p;
  p.marker_id = 7;
  if (small_tag_m > 0) {
    p.marker_2.id = 3;
    p.marker_2.size_m = small_tag_m;
    p.marker_2.x_m = 0.045;
  }
  p.object.z_m = 0.5;
  p.object.roll_rad = 0.3;
  for (PatchParams& patch : p.patches) patch.name.clear();
  ValidateParams(p);
  CameraSimModel model(p);
  cv::Mat pixels;
  CameraTruth truth;
  model.Render(0, model.PosesAt(0), 0, 0, pixels, truth);
  EXPECT_TRUE(cv::imwrite(image, pixels));
  SaveCameraModel(model.camera(0), camera);
  return truth.markers[0].X_CM.ToIsometry();
}

TEST(MarkersCommand, PrintsIdCornersPoseAndErrorAsJson) {
  const std::string image = testing::TempPath("tag.png"), camera = testing::TempPath("cam.yml");
  const Eigen::Isometry3d X_CM = WriteSimImage(image, camera);
  const Result r = Vtpipe("markers " + image + " --camera " + camera +
                          " --dict DICT_APRILTAG_36h11 --size-m 0.04 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(Lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("\"id\":7"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"corners_px\":[["), std::string::npos);
  EXPECT_NE(r.out.find("\"quaternion_wxyz\":["), std::string::npos);
  const auto at = r.out.find("\"translation_m\":[");
  ASSERT_NE(at, std::string::npos);
  double t[3];
  ASSERT_EQ(std::sscanf(r.out.c_str() + at + 17, "%lf,%lf,%lf", &t[0], &t[1], &t[2]), 3);
  EXPECT_NEAR(t[0], X_CM.translation().x(), 1e-3);
  EXPECT_NEAR(t[1], X_CM.translation().y(), 1e-3);
  EXPECT_NEAR(t[2], X_CM.translation().z(), 2e-3);

  const Result text = Vtpipe("markers " + image + " --camera " + camera +
                             " --dict DICT_APRILTAG_36h11 --size-m 0.04 --detector apriltag");
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_NE(text.out.find("1 marker"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("id 7"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("reproj"), std::string::npos) << text.out;
}

TEST(MarkersCommand, JsonParsesAndAnImageNameNeedingEscapesRoundTrips) {
  // A quote, a backslash, a tab and non-ASCII in the file name (quoted for the shell).
  const std::string image = testing::TempPath("ta\"g\\ \t\xc3\xa9.png");
  const std::string camera = testing::TempPath("cam.yml");
  const Eigen::Isometry3d X_CM = WriteSimImage(image, camera);
  const Result r = Vtpipe("markers '" + image + "' --camera " + camera +
                          " --dict DICT_APRILTAG_36h11 --size-m 0.04 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(Lines(r.out), 1) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["image"], image);
  EXPECT_EQ(j["id"], 7);
  ASSERT_EQ(j["corners_px"].size(), 4u);
  for (const nlohmann::json& c : j["corners_px"]) {
    ASSERT_EQ(c.size(), 2u);
    EXPECT_TRUE(c[0].is_number() && c[1].is_number()) << c;
  }
  ASSERT_EQ(j["pose_valid"], true);
  ASSERT_EQ(j["quaternion_wxyz"].size(), 4u);
  EXPECT_TRUE(j["reprojection_error_px"].is_number());
  const std::vector<double> t = j["translation_m"];
  ASSERT_EQ(t.size(), 3u);
  EXPECT_NEAR(t[0], X_CM.translation().x(), 1e-3);
  EXPECT_NEAR(t[1], X_CM.translation().y(), 1e-3);
  EXPECT_NEAR(t[2], X_CM.translation().z(), 2e-3);
  std::remove(image.c_str());
}

TEST(MarkersCommand, TutorialPhotoGivesItsSixMarkers) {
  const std::string data = "../shared/data/aruco-tutorial/";
  if (!std::filesystem::exists(data + "singlemarkersoriginal.jpg")) {
    GTEST_SKIP() << "no " << data << " (the shared data set is absent)";
  }
  const Result r = Vtpipe("markers " + data + "singlemarkersoriginal.jpg --camera " + data +
                          "tutorial_camera_params.yml --dict DICT_6X6_250 --size-m 0.05 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(Lines(r.out), 6) << r.out;
  for (const char* id : {"40", "98", "62", "23", "124", "203"}) {
    EXPECT_NE(r.out.find(std::string("\"id\":") + id + ","), std::string::npos) << id;
  }
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The default detector is the MarkerPose stage's acquisition: beside a 48 px tag it also
// finds a 13 px one (libapriltag at full resolution). With --expect 1 it may stop once
// aruco has found the large tag, as the stage does when it knows how many to expect.
TEST(MarkersCommand, DefaultDetectorFindsASmallTagBesideALargeOne) {
  const std::string image = testing::TempPath("two_tags.png");
  const std::string camera = testing::TempPath("cam.yml");
  WriteSimImage(image, camera, 0.011);
  const std::string base = "markers " + image + " --camera " + camera +
                           " --dict DICT_APRILTAG_36h11 --size-m 0.04 --json";
  const Result all = Vtpipe(base);
  ASSERT_EQ(all.status, 0) << all.err;
  EXPECT_EQ(Lines(all.out), 2) << all.out;
  EXPECT_EQ(Count(all.out, "\"id\":7,"), 1) << all.out;
  EXPECT_EQ(Count(all.out, "\"id\":3,"), 1) << all.out;
  const Result aruco = Vtpipe(base + " --detector aruco");
  ASSERT_EQ(aruco.status, 0) << aruco.err;
  std::printf("small tag beside a large one: default %d markers, aruco %d\n", Lines(all.out),
              Lines(aruco.out));
  const Result expect_one = Vtpipe(base + " --expect 1");
  ASSERT_EQ(expect_one.status, 0) << expect_one.err;
  EXPECT_EQ(Count(expect_one.out, "\"id\":7,"), 1) << expect_one.out;
}

TEST(MarkersCommand, BadImageOrCameraFileIsAClearErrorWithExit2) {
  const std::string image = testing::TempPath("tag.png"), camera = testing::TempPath("cam.yml");
  WriteSimImage(image, camera);
  const std::string junk = testing::TempPath("junk.png");
  std::ofstream(junk) << "not a png";
  Result r = Vtpipe("markers " + junk + " --camera " + camera + " --size-m 0.04");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(junk), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not a readable image"), std::string::npos) << r.err;
  r = Vtpipe("markers " + image + " --camera " + junk + " --size-m 0.04");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(junk), std::string::npos) << r.err;
  r = Vtpipe("markers " + image + " --camera " + camera + " --size-m 0.04 --dict DICT_NOPE");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("DICT_NOPE"), std::string::npos) << r.err;
  r = Vtpipe("markers " + image + " --camera " + camera);  // no --size-m
  EXPECT_EQ(r.status, 2);
}

TEST(MarkerPoseGraph, ValidatesAndRuns) {
  const std::string graph = std::filesystem::exists("graphs/marker_pose.yaml")
                                ? "graphs/marker_pose.yaml"
                                : std::string(VTP_SOURCE_DIR) + "/graphs/marker_pose.yaml";
  Result r = Vtpipe("validate " + graph);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  r = Vtpipe("run " + graph + " --frames 31 --refresh 10");
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("sink: pose 29 valid tracked"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace vtp
