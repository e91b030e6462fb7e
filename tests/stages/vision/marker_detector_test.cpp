// Marker detection: OpenCV's own tutorial expectations on real photos, and the corner
// convention of both backends on a synthetic tag whose corners are known exactly.
#include "stages/marker/marker_detector.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include "pipeline/config_error.h"
#include "stages/marker/apriltag_family_from_aruco.h"
#include "stages/marker/marker_dictionary.h"

namespace vtp {
namespace {

const std::string kData = "../shared/data/aruco-tutorial/";

struct Expected {
  std::string dictionary;
  std::map<int, std::array<cv::Point2f, 4>> corners;
};

/// expected_corners.csv: image,dictionary,id,x0,y0,..,x3,y3 (diamond rows skipped).
std::map<std::string, Expected> ReadExpected() {
  std::map<std::string, Expected> out;
  std::ifstream in(kData + "expected_corners.csv");
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.find("DIAMOND") != std::string::npos) continue;
    std::stringstream s(line);
    std::string image, dictionary, field;
    std::getline(s, image, ',');
    std::getline(s, dictionary, ',');
    std::getline(s, field, ',');
    const int id = std::stoi(field);
    std::array<cv::Point2f, 4> c;
    for (auto& p : c) {
      std::getline(s, field, ',');
      p.x = std::stof(field);
      std::getline(s, field, ',');
      p.y = std::stof(field);
    }
    out[image].dictionary = dictionary == "tutorial_dict.yml" ? kData + dictionary : dictionary;
    out[image].corners[id] = c;
  }
  return out;
}

void CheckTutorialPhotos(CornerRefinement refinement, double tolerance_px) {
  if (!std::filesystem::exists(kData + "expected_corners.csv")) {
    GTEST_SKIP() << "no " << kData << " (the shared data set is absent)";
  }
  const auto expected = ReadExpected();
  ASSERT_EQ(expected.size(), 4u);
  for (const auto& [image_name, want] : expected) {
    SCOPED_TRACE(image_name);
    const cv::Mat gray = cv::imread(kData + image_name, cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(gray.empty());
    MarkerDetectorOptions options;
    options.dictionary = want.dictionary;
    options.refinement.method = refinement;
    MarkerDetector detector(options);
    std::vector<DetectedMarker> found;
    detector.Detect(gray, cv::Rect(), found);
    std::multiset<int> ids;
    for (const DetectedMarker& m : found) ids.insert(m.id);
    std::multiset<int> want_ids;
    for (const auto& [id, c] : want.corners) want_ids.insert(id);
    EXPECT_EQ(ids, want_ids);
    for (const DetectedMarker& m : found) {
      auto it = want.corners.find(m.id);
      if (it == want.corners.end()) continue;
      for (std::size_t k = 0; k < 4; ++k) {
        EXPECT_NEAR(m.corners[k].x, it->second[k].x, tolerance_px)
            << "id " << m.id << " corner " << k;
        EXPECT_NEAR(m.corners[k].y, it->second[k].y, tolerance_px)
            << "id " << m.id << " corner " << k;
      }
    }
  }
}

TEST(MarkerDetector, TutorialPhotosMatchOpenCvTestExpectations) {
  // OpenCV's test runs default parameters, without corner refinement.
  CheckTutorialPhotos(CornerRefinement::kNone, 1.0);
}

TEST(MarkerDetector, TutorialPhotosWithEdgeRefinementStayNearTheGold) {
  // The gold corners are OpenCV's unrefined contour corners, integer and up to a pixel
  // inside the true edges (and up to 1 px off on gboriginal.png, a PNG of the test's
  // JPEG); refined corners move outward onto the edges.
  CheckTutorialPhotos(CornerRefinement::kEdges, 2.0);
}

TEST(MarkerDetector, TutorialPhotosWithScaledSubpixStayNearTheGold) {
  CheckTutorialPhotos(CornerRefinement::kSubpix, 2.0);
}

/// A 36h11 tag, `cell_px` per cell, its black square's top-left pixel at (x0, y0), in a
/// white image, lightly blurred: its corners are at (x0 - 0.5, y0 - 0.5) and so on.
cv::Mat SyntheticTag(int id, int cell_px, int x0, int y0, std::array<cv::Point2f, 4>& corners) {
  const auto dictionary = LoadMarkerDictionary("DICT_APRILTAG_36h11");
  cv::Mat tag;
  cv::aruco::drawMarker(dictionary, id, 8 * cell_px, tag, 1);
  cv::Mat image(480, 640, CV_8UC1, cv::Scalar(230));
  cv::Mat dark;
  tag.convertTo(dark, CV_8U, 200.0 / 255.0, 30);  // black 30, white 230
  dark.copyTo(image(cv::Rect(x0, y0, tag.cols, tag.rows)));
  cv::GaussianBlur(image, image, cv::Size(5, 5), 0.8);
  const float s = static_cast<float>(tag.cols);
  const cv::Point2f tl(static_cast<float>(x0) - 0.5f, static_cast<float>(y0) - 0.5f);
  corners = {tl, tl + cv::Point2f(s, 0), tl + cv::Point2f(s, s), tl + cv::Point2f(0, s)};
  return image;
}

void ExpectCorners(const std::vector<DetectedMarker>& found, int id,
                   const std::array<cv::Point2f, 4>& want, double tolerance_px) {
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].id, id);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_NEAR(found[0].corners[k].x, want[k].x, tolerance_px) << "corner " << k;
    EXPECT_NEAR(found[0].corners[k].y, want[k].y, tolerance_px) << "corner " << k;
  }
}

TEST(MarkerDetector, BothBackendsUseOpenCvCornerOrderAndPixelConvention) {
  std::array<cv::Point2f, 4> want;
  const cv::Mat image = SyntheticTag(7, 6, 200, 150, want);
  for (MarkerBackend backend : {MarkerBackend::kAruco, MarkerBackend::kAprilTag}) {
    SCOPED_TRACE(backend == MarkerBackend::kAruco ? "aruco" : "apriltag");
    MarkerDetectorOptions options;
    options.backend = backend;
    options.apriltag_quad_decimate = 1;
    options.refinement.method = CornerRefinement::kNone;
    std::vector<DetectedMarker> found;
    MarkerDetector(options).Detect(image, cv::Rect(), found);
    // Unrefined: aruco's contour corners sit up to a pixel inside; libapriltag's own
    // edge refinement is within a few tenths once shifted by -0.5.
    ExpectCorners(found, 7, want, backend == MarkerBackend::kAruco ? 1.0 : 0.3);
    options.refinement.method = CornerRefinement::kEdges;
    found.clear();
    MarkerDetector(options).Detect(image, cv::Rect(), found);
    ExpectCorners(found, 7, want, 0.05);
  }
}

TEST(MarkerDetector, RegionOfInterestGivesFullImageCoordinates) {
  std::array<cv::Point2f, 4> want;
  const cv::Mat image = SyntheticTag(3, 6, 300, 200, want);
  MarkerDetector detector(MarkerDetectorOptions{});
  std::vector<DetectedMarker> found;
  detector.Detect(image, cv::Rect(270, 170, 110, 110), found);
  ExpectCorners(found, 3, want, 0.05);
  found.clear();
  detector.Detect(image, cv::Rect(0, 0, 200, 200), found);  // the tag is elsewhere
  EXPECT_TRUE(found.empty());
}

/// The apriltag backend as MarkerPose acquires with it: aruco first, one expected marker.
MarkerDetectorOptions ArucoFirstOptions() {
  MarkerDetectorOptions options;
  options.backend = MarkerBackend::kAprilTag;
  options.aruco_first = true;
  options.expected_markers = 1;
  options.small_side_px = 32;
  options.apriltag_retry_full_resolution = true;
  return options;
}

TEST(MarkerDetector, ArucoFirstRunsLibapriltagOnlyWhenAMarkerMayBeMissing) {
  MarkerDetectorOptions options = ArucoFirstOptions();
  std::array<cv::Point2f, 4> want;
  {  // a 48 px tag: aruco finds it, libapriltag never runs
    MarkerDetector detector(options);
    std::vector<DetectedMarker> found;
    detector.Detect(SyntheticTag(7, 6, 200, 150, want), cv::Rect(), found);
    ExpectCorners(found, 7, want, 0.05);
    EXPECT_EQ(detector.apriltag_acquisitions(), 0u);
    EXPECT_EQ(detector.full_resolution_retries(), 0u);
  }
  {  // a 24 px tag, below small_side_px, seen by aruco: libapriltag at decimate 1 directly
    MarkerDetector detector(options);
    std::vector<DetectedMarker> found;
    detector.Detect(SyntheticTag(5, 3, 300, 200, want), cv::Rect(), found);
    ExpectCorners(found, 5, want, 0.35);
    EXPECT_EQ(detector.apriltag_acquisitions(), 1u);
    EXPECT_EQ(detector.full_resolution_retries(), 0u);
  }
  {  // a 16 px tag aruco misses: decimate 2 finds it small, so the search is repeated at 1
    MarkerDetector detector(options);
    std::vector<DetectedMarker> found;
    detector.Detect(SyntheticTag(5, 2, 300, 200, want), cv::Rect(), found);
    ExpectCorners(found, 5, want, 0.35);  // 2 px cells, sharp edges
    EXPECT_EQ(detector.apriltag_acquisitions(), 1u);
    EXPECT_EQ(detector.full_resolution_retries(), 1u);
  }
  {  // two tags expected, one in the image: the search goes on to libapriltag
    options.expected_markers = 2;
    MarkerDetector detector(options);
    std::vector<DetectedMarker> found;
    detector.Detect(SyntheticTag(7, 6, 200, 150, want), cv::Rect(), found);
    ExpectCorners(found, 7, want, 0.05);
    EXPECT_EQ(detector.apriltag_acquisitions(), 1u);
  }
}

// While nothing libapriltag could add is in sight (a listed marker hidden), it runs on one
// full-frame search in apriltag_backoff_searches; aruco still runs on every one, so a
// marker it can see is found at once, and one only libapriltag sees within N searches.
TEST(MarkerDetector, FruitlessLibapriltagSearchesBackOff) {
  MarkerDetectorOptions options = ArucoFirstOptions();
  options.apriltag_backoff_searches = 5;
  const cv::Mat empty(480, 640, CV_8UC1, cv::Scalar(230));
  std::array<cv::Point2f, 4> want;
  std::vector<DetectedMarker> found;
  {
    MarkerDetector detector(options);
    for (int i = 0; i < 7; ++i) {
      found.clear();
      detector.Detect(empty, cv::Rect(), found);
      EXPECT_TRUE(found.empty());
    }
    // Searches 1 and 6 ran libapriltag (decimate 2, then 1); the other five were aruco's.
    EXPECT_EQ(detector.apriltag_acquisitions(), 2u);
    EXPECT_EQ(detector.full_resolution_retries(), 2u);
    EXPECT_EQ(detector.apriltag_backoffs(), 5u);
    // A 16 px tag that aruco misses appears: found on the next libapriltag search, the
    // 11th, after the backed-off 8th to 10th.
    const cv::Mat small = SyntheticTag(5, 2, 300, 200, want);
    int found_at = 0;
    for (int search = 8; search <= 12 && found_at == 0; ++search) {
      found.clear();
      detector.Detect(small, cv::Rect(), found);
      if (!found.empty()) found_at = search;
    }
    EXPECT_EQ(found_at, 11);
    ExpectCorners(found, 5, want, 0.35);
    // A 48 px tag that aruco sees is found at once, whatever the back-off.
    found.clear();
    detector.Detect(empty, cv::Rect(), found);  // fruitless again
    found.clear();
    detector.Detect(SyntheticTag(7, 6, 200, 150, want), cv::Rect(), found);
    ExpectCorners(found, 7, want, 0.05);
  }
  {  // 1: libapriltag on every search where aruco may have missed a marker
    options.apriltag_backoff_searches = 1;
    MarkerDetector detector(options);
    for (int i = 0; i < 4; ++i) {
      found.clear();
      detector.Detect(empty, cv::Rect(), found);
    }
    EXPECT_EQ(detector.apriltag_acquisitions(), 4u);
    EXPECT_EQ(detector.apriltag_backoffs(), 0u);
  }
}

TEST(MarkerDetector, FamilyFromArucoPacksBitsAsLibapriltagsOwnFamily) {
  // OpenCV's DICT_APRILTAG_36h11 holds libapriltag's tag36h11 codes: packing its bits in
  // tag36h11's cell order must give tag36h11's codes exactly, id by id.
  apriltag_family_t* tag36h11 = tag36h11_create();
  AprilTagFamilyFromAruco from_aruco(*LoadMarkerDictionary("DICT_APRILTAG_36h11"),
                                     "DICT_APRILTAG_36h11");
  ASSERT_EQ(from_aruco.family()->ncodes, tag36h11->ncodes);
  for (std::uint32_t id = 0; id < tag36h11->ncodes; ++id) {
    ASSERT_EQ(from_aruco.code(static_cast<int>(id)), tag36h11->codes[id]) << "id " << id;
  }
  tag36h11_destroy(tag36h11);
}

TEST(MarkerDetector, LibapriltagReadsTheArucoTutorialPhotos) {
  // DICT_6X6_250 and the tutorial's custom dictionary through a family made from them:
  // the gold ids of OpenCV's test, corners within 2 px (the gold is OpenCV's unrefined
  // contour corners in integer pixels, which sit up to a pixel inside the square).
  if (!std::filesystem::exists(kData + "expected_corners.csv")) GTEST_SKIP() << "no " << kData;
  for (const auto& [image_name, want] : ReadExpected()) {
    SCOPED_TRACE(image_name);
    MarkerDetectorOptions options;
    options.backend = MarkerBackend::kAprilTag;
    options.apriltag_quad_decimate = 1;
    options.dictionary = want.dictionary;
    MarkerDetector detector(options);
    std::vector<DetectedMarker> found;
    detector.Detect(cv::imread(kData + image_name, cv::IMREAD_GRAYSCALE), cv::Rect(), found);
    std::set<int> ids, want_ids;
    for (const DetectedMarker& m : found) ids.insert(m.id);
    for (const auto& [id, c] : want.corners) want_ids.insert(id);
    EXPECT_EQ(ids, want_ids);
    for (const DetectedMarker& m : found) {
      auto it = want.corners.find(m.id);
      if (it == want.corners.end()) continue;
      for (std::size_t k = 0; k < 4; ++k) {
        EXPECT_LT(cv::norm(m.corners[k] - it->second[k]), 2.0) << "id " << m.id << " corner " << k;
      }
    }
  }
}

TEST(MarkerDetector, UnknownDictionaryAndUndecodableFamilyAreConfigErrors) {
  MarkerDetectorOptions options;
  options.dictionary = "DICT_9X9_1";
  EXPECT_THROW(MarkerDetector{options}, ConfigError);
  options.dictionary = "DICT_7X7_50";  // libapriltag reads 4x4, 5x5 and 6x6 bits
  options.backend = MarkerBackend::kAprilTag;
  EXPECT_THROW(MarkerDetector{options}, ConfigError);
  options.backend = MarkerBackend::kAruco;
  options.dictionary = kData + "detector_params.yml";  // a file, but not a dictionary
  if (std::filesystem::exists(options.dictionary)) {
    EXPECT_THROW(MarkerDetector{options}, ConfigError);
  }
}

}  // namespace
}  // namespace vtp
