// `vtpipe track` as a user runs it: image files of a known motion in, one JSON line per
// image and patch out; clear errors and exit code 2 for bad --init and bad images.

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "stages/ssd/ssd_warp.h"
#include "tests/stages/vision/ssd_test_images.h"
#include "tests/testing/temp_path.h"

#ifndef VTPIPE_BINARY
#error "VTPIPE_BINARY must name the vtpipe executable"
#endif

namespace vtp {
namespace {

struct Result {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

Result RunVtpipe(const std::string& args) {
  Result r;
  const std::string command = std::string(VTPIPE_BINARY) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) r.output += buf;
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t end = text.find('\n', start);
    lines.push_back(text.substr(start, end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return lines;
}

class TrackCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const cv::Mat photo = ssd::testing::LoadPhoto();
    ASSERT_FALSE(photo.empty());
    // Five frames: the photograph moved by (1.5 k, −0.75 k) px and rotated by 0.01 k rad
    // about (400, 300).
    for (int k = 0; k < 5; ++k) {
      const Eigen::Matrix3d A =
          ssd::testing::AffineAbout(400, 300, 0.01 * k, 1, 0, 1.5 * k, -0.75 * k);
      motions_.push_back(A);
      const std::string path = testing::TempPath("frame" + std::to_string(k) + ".png");
      ASSERT_TRUE(cv::imwrite(path, ssd::testing::WarpImage(photo, A)));
      paths_.push_back(path);
      list_ += " " + path;
    }
  }
  void TearDown() override {
    for (const std::string& p : paths_) std::remove(p.c_str());
  }
  std::vector<Eigen::Matrix3d> motions_;
  std::vector<std::string> paths_;
  std::string list_;
};

/// The raw JSON value of `key` in a one-line object of scalars and flat arrays
/// ("3", "\"a\"", "[1.5,2]", "true"), or "" when the key is absent.
std::string JsonValue(const std::string& line, const std::string& key) {
  const std::string tag = "\"" + key + "\":";
  const std::size_t at = line.find(tag);
  if (at == std::string::npos) return "";
  const std::size_t begin = at + tag.size();
  std::size_t end = std::string::npos;
  if (line[begin] == '[') {
    end = line.find(']', begin);
    if (end != std::string::npos) ++end;
  } else if (line[begin] == '"') {
    end = line.find('"', begin + 1);
    if (end != std::string::npos) ++end;
  } else {
    end = line.find_first_of(",}", begin);
  }
  return end == std::string::npos ? "" : line.substr(begin, end - begin);
}

TEST_F(TrackCli, JsonLinesPerImageAndPatchFollowTheMotion) {
  const Result r =
      RunVtpipe("track" + list_ + " --init 'a:368,314,32,32;436,256,32,32' --warp affine --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<std::string> lines = Lines(r.output);
  ASSERT_EQ(lines.size(), 10u) << r.output;
  const Eigen::Vector2d start[2] = {{383.5, 329.5}, {451.5, 271.5}};
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string& line = lines[i];
    ASSERT_TRUE(line.starts_with("{\"frame\":") && line.ends_with("}")) << line;
    for (const char* key : {"image", "parameters", "residual", "reacquired", "iterations"}) {
      EXPECT_FALSE(JsonValue(line, key).empty()) << key << " in " << line;
    }
    const int frame = std::stoi(JsonValue(line, "frame"));
    const int patch = static_cast<int>(i % 2);
    EXPECT_EQ(frame, static_cast<int>(i / 2));
    EXPECT_EQ(JsonValue(line, "patch"), patch == 0 ? "\"a\"" : "\"patch_1\"");
    EXPECT_EQ(JsonValue(line, "warp"), "\"affine\"");
    EXPECT_EQ(JsonValue(line, "converged"), "true") << line;
    Eigen::Vector2d centre;
    ASSERT_EQ(
        std::sscanf(JsonValue(line, "center_px").c_str(), "[%lf,%lf]", &centre.x(), &centre.y()), 2)
        << line;
    const Eigen::Vector2d truth =
        ssd::ApplyWarp(motions_[static_cast<std::size_t>(frame)], start[patch]);
    EXPECT_LT((centre - truth).norm(), 0.15) << lines[i];
  }
}

TEST_F(TrackCli, JsonParsesAndAnImageNameNeedingEscapesRoundTrips) {
  // A quote, a backslash, a tab and non-ASCII in the file name (quoted for the shell).
  const std::string odd = testing::TempPath("fr\"ame\\ \t\xc3\xa9.png");
  ASSERT_TRUE(cv::imwrite(odd, cv::imread(paths_[1], cv::IMREAD_UNCHANGED)));
  const Result r = RunVtpipe("track " + paths_[0] + " '" + odd +
                             "' --init 'tip:368,314,32,32' --warp similarity --json");
  std::remove(odd.c_str());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<std::string> lines = Lines(r.output);
  ASSERT_EQ(lines.size(), 2u) << r.output;
  const nlohmann::json j = nlohmann::json::parse(lines[1]);
  EXPECT_EQ(j["frame"], 1);
  EXPECT_EQ(j["image"], odd);
  EXPECT_EQ(j["patch"], "tip");
  EXPECT_EQ(j["warp"], "similarity");
  EXPECT_EQ(j["parameters"].size(), 4u) << j;
  ASSERT_EQ(j["center_px"].size(), 2u);
  const Eigen::Vector2d centre(j["center_px"][0].get<double>(), j["center_px"][1].get<double>());
  EXPECT_LT((centre - ssd::ApplyWarp(motions_[1], {383.5, 329.5})).norm(), 0.15) << j;
  EXPECT_TRUE(j["residual"].is_number());
  EXPECT_TRUE(j["converged"].is_boolean());
  EXPECT_TRUE(j["reacquired"].is_boolean());
  EXPECT_TRUE(j["iterations"].is_number_integer());
}

TEST_F(TrackCli, TextOutputNamesEachPatch) {
  const Result r = RunVtpipe("track" + list_ + " --init 'tip:368,314,32,32' --warp translation");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<std::string> lines = Lines(r.output);
  ASSERT_EQ(lines.size(), 5u) << r.output;
  EXPECT_NE(lines[4].find(" tip center "), std::string::npos) << lines[4];
  EXPECT_NE(lines[4].find("converged yes"), std::string::npos) << lines[4];
}

TEST_F(TrackCli, BadInputIsAClearErrorWithExitCode2) {
  Result r = RunVtpipe("track" + list_ + " --init '368,314,32'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--init: entry 1 '368,314,32'"), std::string::npos) << r.output;

  r = RunVtpipe("track" + list_ + " --init 'edge:630,10,32,32'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("patch 'edge'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not inside"), std::string::npos) << r.output;

  r = RunVtpipe("track " + paths_[0] + " /nonexistent/frame.png --init '368,314,32,32'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("no such file '/nonexistent/frame.png' (image 2)"), std::string::npos)
      << r.output;

  const std::string junk = testing::TempPath("junk.png");
  FILE* f = std::fopen(junk.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs("not an image", f);
  std::fclose(f);
  r = RunVtpipe("track " + paths_[0] + " " + junk + " --init '368,314,32,32'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("cannot decode the image"), std::string::npos) << r.output;
  std::remove(junk.c_str());

  r = RunVtpipe("track" + list_ + " --init '368,314,32,32' --warp projective");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--warp projective"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace vtp
