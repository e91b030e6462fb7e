#include "stages/view/foxglove_convert.h"

#include <cmath>
#include <cstring>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

namespace vtp::view {
namespace {

constexpr std::int64_t kStampNs = 1'700'000'000'123'456'789;

TactileFrame MakeFrame(int rows, int cols) {
  TactileFrame frame;
  frame.rows = rows;
  frame.cols = cols;
  frame.pitch_m = 0.002;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) frame.at(r, c) = static_cast<float>(r * 10 + c) + 0.25f;
  }
  return frame;
}

float FloatAt(const std::string& data, std::size_t offset) {
  // Little-endian, whatever the host.
  std::uint32_t bits = 0;
  for (int i = 0; i < 4; ++i) {
    bits |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(data[offset + i])) << (8 * i);
  }
  float value = 0;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

std::array<std::uint8_t, 3> RgbAt(const foxglove::RawImage& image, int x, int y) {
  const std::size_t at = static_cast<std::size_t>(y) * image.step() + 3u * x;
  return {static_cast<std::uint8_t>(image.data()[at]),
          static_cast<std::uint8_t>(image.data()[at + 1]),
          static_cast<std::uint8_t>(image.data()[at + 2])};
}

TEST(FoxgloveTimestamp, SplitsNanoseconds) {
  google::protobuf::Timestamp t;
  SetTimestamp(kStampNs, &t);
  EXPECT_EQ(t.seconds(), 1'700'000'000);
  EXPECT_EQ(t.nanos(), 123'456'789);
  SetTimestamp(-1, &t);
  EXPECT_EQ(t.seconds(), -1);
  EXPECT_EQ(t.nanos(), 999'999'999);
}

TEST(TactileRawImage, Float32BytesDecodeToTheValues) {
  const TactileFrame frame = MakeFrame(3, 5);
  foxglove::RawImage image;
  std::string why;
  ASSERT_TRUE(TactileFrameToRawImage(frame, kStampNs, "left_sensor",
                                     {TactileImageMode::kFloat32, 1.0, 1}, &image, &why))
      << why;
  EXPECT_EQ(image.encoding(), "32FC1");
  EXPECT_EQ(image.width(), 5u);
  EXPECT_EQ(image.height(), 3u);
  EXPECT_EQ(image.step(), 20u);
  EXPECT_EQ(image.frame_id(), "left_sensor");
  EXPECT_EQ(image.timestamp().seconds(), 1'700'000'000);
  EXPECT_EQ(image.timestamp().nanos(), 123'456'789);
  ASSERT_EQ(image.data().size(), 3u * 20u);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 5; ++c) {
      EXPECT_EQ(FloatAt(image.data(), static_cast<std::size_t>(r) * image.step() + 4u * c),
                frame.at(r, c));
    }
  }
}

TEST(TactileRawImage, UpscaleDrawsEachTaxelAsABlock) {
  const TactileFrame frame = MakeFrame(2, 3);
  constexpr int k = 4;
  foxglove::RawImage image;
  ASSERT_TRUE(
      TactileFrameToRawImage(frame, kStampNs, "s", {TactileImageMode::kFloat32, 1.0, k}, &image));
  EXPECT_EQ(image.width(), 3u * k);
  EXPECT_EQ(image.height(), 2u * k);
  EXPECT_EQ(image.step(), 4u * 3u * k);
  ASSERT_EQ(image.data().size(), static_cast<std::size_t>(image.step()) * image.height());
  for (int y = 0; y < 2 * k; ++y) {
    for (int x = 0; x < 3 * k; ++x) {
      EXPECT_EQ(FloatAt(image.data(), static_cast<std::size_t>(y) * image.step() + 4u * x),
                frame.at(y / k, x / k))
          << "pixel " << x << ", " << y;
    }
  }
}

TEST(TactileRawImage, ColorMapTopForMaxBottomForZero) {
  TactileFrame frame = MakeFrame(8, 8);
  frame.at(0, 0) = 0;
  frame.at(7, 7) = 500;  // the maximum; full scale 500 Pa
  frame.at(3, 3) = 900;  // above full scale: clamped
  frame.at(4, 4) = -5;   // below zero: clamped
  constexpr int k = 3;
  foxglove::RawImage image;
  ASSERT_TRUE(
      TactileFrameToRawImage(frame, kStampNs, "s", {TactileImageMode::kColorMap, 500, k}, &image));
  EXPECT_EQ(image.encoding(), "rgb8");
  EXPECT_EQ(image.width(), 24u);
  EXPECT_EQ(image.height(), 24u);
  EXPECT_EQ(image.step(), 72u);
  ASSERT_EQ(image.data().size(), 72u * 24u);
  const auto top = ColorMapRgb(1.0);
  const auto bottom = ColorMapRgb(0.0);
  EXPECT_EQ(top, (std::array<std::uint8_t, 3>{253, 231, 37}));
  EXPECT_EQ(bottom, (std::array<std::uint8_t, 3>{68, 1, 84}));
  for (int i = 0; i < k; ++i) {
    EXPECT_EQ(RgbAt(image, 7 * k + i, 7 * k + i), top);
    EXPECT_EQ(RgbAt(image, i, k - 1 - i), bottom);
    EXPECT_EQ(RgbAt(image, 3 * k + i, 3 * k), top);
    EXPECT_EQ(RgbAt(image, 4 * k, 4 * k + i), bottom);
  }
  // A mid value is neither end, and the map brightens monotonically in green.
  EXPECT_NE(ColorMapRgb(0.5), top);
  EXPECT_NE(ColorMapRgb(0.5), bottom);
  for (double f = 0; f < 1; f += 0.05) EXPECT_LE(ColorMapRgb(f)[1], ColorMapRgb(f + 0.05)[1]);
  EXPECT_EQ(ColorMapRgb(std::nan("")), bottom);
}

TEST(TactileRawImage, RefusesUnusableInput) {
  foxglove::RawImage image;
  std::string why;
  TactileFrame frame = MakeFrame(4, 4);
  frame.rows = 0;
  EXPECT_FALSE(TactileFrameToRawImage(frame, kStampNs, "s", {}, &image, &why));
  EXPECT_NE(why.find("0 x 4"), std::string::npos) << why;
  EXPECT_EQ(image.data().size(), 0u);

  frame.rows = 64;
  frame.cols = 64;  // 4096 > kMaxTaxels
  EXPECT_FALSE(TactileFrameToRawImage(frame, kStampNs, "s", {}, &image, &why));
  EXPECT_NE(why.find("exceeds"), std::string::npos) << why;

  frame = MakeFrame(4, 4);
  EXPECT_FALSE(TactileFrameToRawImage(frame, kStampNs, "s", {TactileImageMode::kColorMap, 0, 1},
                                      &image, &why));
  EXPECT_NE(why.find("full_scale"), std::string::npos) << why;
  EXPECT_FALSE(TactileFrameToRawImage(frame, kStampNs, "s", {TactileImageMode::kFloat32, 1, 0},
                                      &image, &why));
  EXPECT_NE(why.find("upscale"), std::string::npos) << why;
}

TEST(GreyRawImage, Mono8CopiesThePixels) {
  GreyImage grey;
  grey.width = 7;
  grey.height = 5;
  for (int y = 0; y < grey.height; ++y) {
    for (int x = 0; x < grey.width; ++x) grey.at(x, y) = static_cast<std::uint8_t>(x * 30 + y);
  }
  foxglove::RawImage image;
  ASSERT_TRUE(GreyImageToRawImage(grey, kStampNs, "optical", &image));
  EXPECT_EQ(image.encoding(), "mono8");
  EXPECT_EQ(image.width(), 7u);
  EXPECT_EQ(image.height(), 5u);
  EXPECT_EQ(image.step(), 7u);
  ASSERT_EQ(image.data().size(), 35u);
  EXPECT_EQ(static_cast<std::uint8_t>(image.data()[3 * 7 + 6]), grey.at(6, 3));

  std::string why;
  grey.width = 0;
  EXPECT_FALSE(GreyImageToRawImage(grey, kStampNs, "optical", &image, &why));
  EXPECT_FALSE(why.empty());
  grey.width = 1000;
  grey.height = 1000;  // larger than the buffer
  EXPECT_FALSE(GreyImageToRawImage(grey, kStampNs, "optical", &image, &why));
  EXPECT_NE(why.find("exceeds"), std::string::npos) << why;
}

CameraFrame MakeCameraFrame(int channels) {
  auto pool = ImagePool::Create({64, 48, channels}, 1);
  CameraFrame frame;
  frame.image = pool->Acquire();
  cv::Mat view = frame.image.MutableView();
  for (int y = 0; y < view.rows; ++y) {
    for (int x = 0; x < view.cols; ++x) {
      for (int c = 0; c < channels; ++c) {
        view.ptr<std::uint8_t>(y)[x * channels + c] =
            static_cast<std::uint8_t>(40 + 2 * x + y + 30 * c);
      }
    }
  }
  return frame;
}

void ExpectJpegDecodesClose(const CameraFrame& frame, int flags) {
  foxglove::CompressedImage jpeg;
  std::string why;
  ASSERT_TRUE(CameraFrameToCompressedImage(frame, kStampNs, "camera_0", &jpeg, &why, 90)) << why;
  EXPECT_EQ(jpeg.format(), "jpeg");
  EXPECT_EQ(jpeg.frame_id(), "camera_0");
  EXPECT_EQ(jpeg.timestamp().nanos(), 123'456'789);
  const std::vector<std::uint8_t> bytes(jpeg.data().begin(), jpeg.data().end());
  const cv::Mat decoded = cv::imdecode(bytes, flags);
  const cv::Mat original = frame.image.View();
  ASSERT_EQ(decoded.rows, original.rows);
  ASSERT_EQ(decoded.cols, original.cols);
  ASSERT_EQ(decoded.channels(), original.channels());
  cv::Mat diff;
  cv::absdiff(decoded, original, diff);
  const double mean_error = cv::mean(diff)[0];
  EXPECT_LT(mean_error, 3.0);
}

TEST(CameraCompressedImage, JpegDecodesBackGreyAndBgr) {
  ExpectJpegDecodesClose(MakeCameraFrame(1), cv::IMREAD_GRAYSCALE);
  ExpectJpegDecodesClose(MakeCameraFrame(3), cv::IMREAD_COLOR);
}

TEST(CameraCompressedImage, RefusesEmptyImageAndBadQuality) {
  foxglove::CompressedImage jpeg;
  std::string why;
  EXPECT_FALSE(CameraFrameToCompressedImage(CameraFrame{}, kStampNs, "c", &jpeg, &why));
  EXPECT_NE(why.find("no image"), std::string::npos) << why;
  EXPECT_FALSE(CameraFrameToCompressedImage(MakeCameraFrame(1), kStampNs, "c", &jpeg, &why, 101));
  EXPECT_NE(why.find("quality"), std::string::npos) << why;
}

TEST(ContactAnnotations, CircleAtTheCentroidInPixels) {
  EXPECT_DOUBLE_EQ(TaxelPositionToImagePx(0, 0.002, 1), 0.5);       // taxel 0's centre
  EXPECT_DOUBLE_EQ(TaxelPositionToImagePx(0, 0.002, 4), 2.0);       // (4 - 1) / 2 + 0.5
  EXPECT_DOUBLE_EQ(TaxelPositionToImagePx(0.004, 0.002, 4), 10.0);  // taxel 2: 2·4 + 2

  ContactSet contacts;
  contacts.count = 1;
  ContactSet::Contact& c = contacts.contacts[0];
  c.id = 7;
  c.x_m = 0.003;  // 1.5 taxels along columns
  c.y_m = 0.005;  // 2.5 taxels along rows
  c.force_n = 1.5;
  c.orientation_rad = std::numbers::pi / 2;      // along +y (down the image)
  c.area_m2 = std::numbers::pi * 0.002 * 0.002;  // a disc of radius one pitch
  foxglove::ImageAnnotations annotations;
  std::string why;
  ContactAnnotationOptions options;
  options.pitch_m = 0.002;
  options.upscale = 4;
  options.line_taxels_per_n = 2.0;
  ASSERT_TRUE(ContactSetToImageAnnotations(contacts, kStampNs, options, &annotations, &why)) << why;
  ASSERT_EQ(annotations.circles_size(), 1);
  const foxglove::CircleAnnotation& circle = annotations.circles(0);
  EXPECT_DOUBLE_EQ(circle.position().x(), (1.5 + 0.5) * 4);
  EXPECT_DOUBLE_EQ(circle.position().y(), (2.5 + 0.5) * 4);
  EXPECT_NEAR(circle.diameter(), 2 * 4, 1e-9);  // two taxels across
  EXPECT_EQ(circle.timestamp().seconds(), 1'700'000'000);

  ASSERT_EQ(annotations.points_size(), 1);
  const foxglove::PointsAnnotation& line = annotations.points(0);
  EXPECT_EQ(line.type(), foxglove::PointsAnnotation::LINE_LIST);
  ASSERT_EQ(line.points_size(), 2);
  // 2 taxels/N · 1.5 N = 3 taxels = 12 px long, vertical, centred on the centroid.
  EXPECT_NEAR(line.points(0).x(), 8, 1e-9);
  EXPECT_NEAR(line.points(1).x(), 8, 1e-9);
  EXPECT_NEAR(line.points(1).y() - line.points(0).y(), 12, 1e-9);
  EXPECT_NEAR(line.points(0).y() + line.points(1).y(), 2 * 12, 1e-9);

  ASSERT_EQ(annotations.texts_size(), 1);
  EXPECT_EQ(annotations.texts(0).text(), "7: 1.50 N");

  // Twice the force, twice the line.
  contacts.contacts[0].force_n = 3.0;
  ASSERT_TRUE(ContactSetToImageAnnotations(contacts, kStampNs, options, &annotations));
  EXPECT_NEAR(annotations.points(0).points(1).y() - annotations.points(0).points(0).y(), 24, 1e-9);
}

TEST(ContactAnnotations, RefusesBadInput) {
  ContactSet contacts;
  foxglove::ImageAnnotations annotations;
  std::string why;
  ContactAnnotationOptions options;  // pitch 0
  EXPECT_FALSE(ContactSetToImageAnnotations(contacts, kStampNs, options, &annotations, &why));
  EXPECT_NE(why.find("pitch"), std::string::npos) << why;
  options.pitch_m = 0.002;
  contacts.count = ContactSet::kMaxContacts + 1;
  EXPECT_FALSE(ContactSetToImageAnnotations(contacts, kStampNs, options, &annotations, &why));
  EXPECT_NE(why.find("count"), std::string::npos) << why;
  contacts.count = 1;
  contacts.contacts[0].x_m = std::nan("");
  EXPECT_FALSE(ContactSetToImageAnnotations(contacts, kStampNs, options, &annotations, &why));
  EXPECT_EQ(annotations.circles_size(), 0);
}

MarkerPose MakeMarkerPose() {
  MarkerPose pose;
  pose.object.assign("tube");
  pose.valid = true;
  pose.X_CO.translation_m = {0.1, -0.2, 0.8};
  pose.X_CO.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  pose.has_world = true;
  pose.X_WO.translation_m = {1, 2, 3};
  pose.X_WO.rotation =
      Eigen::Quaterniond(Eigen::AngleAxisd(-0.7, Eigen::Vector3d(1, 1, 0).normalized()));
  pose.marker_count = 2;
  for (int i = 0; i < 2; ++i) {
    MarkerObservation& m = pose.markers[static_cast<std::size_t>(i)];
    m.id = 10 + i;
    m.corners_px = {Eigen::Vector2f(100.f + 50 * i, 200.f), Eigen::Vector2f(140.f + 50 * i, 201.f),
                    Eigen::Vector2f(139.f + 50 * i, 240.f), Eigen::Vector2f(99.f + 50 * i, 239.f)};
    m.X_CM.translation_m = {0.01 * i, 0.02, 0.75};
    m.X_CM.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitX()));
  }
  return pose;
}

TEST(MarkerAnnotations, PolygonOfTheCornersAndIdText) {
  const MarkerPose pose = MakeMarkerPose();
  foxglove::ImageAnnotations annotations;
  std::string why;
  ASSERT_TRUE(MarkerPoseToImageAnnotations(pose, kStampNs, &annotations, &why)) << why;
  ASSERT_EQ(annotations.points_size(), 2);
  ASSERT_EQ(annotations.texts_size(), 2);
  for (int i = 0; i < 2; ++i) {
    const foxglove::PointsAnnotation& polygon = annotations.points(i);
    EXPECT_EQ(polygon.type(), foxglove::PointsAnnotation::LINE_LOOP);
    ASSERT_EQ(polygon.points_size(), 4);
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector2f& corner = pose.markers[static_cast<std::size_t>(i)].corners_px[j];
      // vtpipe's pixel-centre coordinates, shifted to Foxglove's corner origin.
      EXPECT_DOUBLE_EQ(polygon.points(j).x(), corner.x() + kFoxglovePixelOffset);
      EXPECT_DOUBLE_EQ(polygon.points(j).y(), corner.y() + kFoxglovePixelOffset);
    }
    EXPECT_EQ(annotations.texts(i).text(), std::to_string(10 + i));
  }
  MarkerPose bad = pose;
  bad.marker_count = -1;
  EXPECT_FALSE(MarkerPoseToImageAnnotations(bad, kStampNs, &annotations, &why));
  EXPECT_NE(why.find("marker_count"), std::string::npos) << why;
}

void ExpectTransform(const foxglove::FrameTransform& t, std::string_view parent,
                     std::string_view child, const Pose3& X) {
  EXPECT_EQ(t.parent_frame_id(), parent);
  EXPECT_EQ(t.child_frame_id(), child);
  EXPECT_DOUBLE_EQ(t.translation().x(), X.translation_m.x());
  EXPECT_DOUBLE_EQ(t.translation().y(), X.translation_m.y());
  EXPECT_DOUBLE_EQ(t.translation().z(), X.translation_m.z());
  const Eigen::Quaterniond q = X.rotation.normalized();
  EXPECT_NEAR(t.rotation().x(), q.x(), 1e-15);
  EXPECT_NEAR(t.rotation().y(), q.y(), 1e-15);
  EXPECT_NEAR(t.rotation().z(), q.z(), 1e-15);
  EXPECT_NEAR(t.rotation().w(), q.w(), 1e-15);
  EXPECT_EQ(t.timestamp().seconds(), 1'700'000'000);
  EXPECT_EQ(t.timestamp().nanos(), 123'456'789);
}

TEST(MarkerTransforms, ObjectMarkersAndWorld) {
  const MarkerPose pose = MakeMarkerPose();
  foxglove::FrameTransforms transforms;
  std::string why;
  ASSERT_TRUE(MarkerPoseToFrameTransforms(pose, kStampNs, "camera_0", &transforms, &why)) << why;
  ASSERT_EQ(transforms.transforms_size(), 4);
  ExpectTransform(transforms.transforms(0), "camera_0", "tube", pose.X_CO);
  ExpectTransform(transforms.transforms(1), "camera_0", "marker_10", pose.markers[0].X_CM);
  ExpectTransform(transforms.transforms(2), "camera_0", "marker_11", pose.markers[1].X_CM);
  ExpectTransform(transforms.transforms(3), "world", "tube", pose.X_WO);
  // The rotation field order is x, y, z, w: a rotation about z has only z and w.
  EXPECT_NEAR(transforms.transforms(0).rotation().z(), std::sin(0.15), 1e-15);
  EXPECT_NEAR(transforms.transforms(0).rotation().w(), std::cos(0.15), 1e-15);
  EXPECT_EQ(transforms.transforms(0).rotation().x(), 0);

  MarkerPose no_world = pose;
  no_world.has_world = false;
  ASSERT_TRUE(MarkerPoseToFrameTransforms(no_world, kStampNs, "camera_0", &transforms));
  EXPECT_EQ(transforms.transforms_size(), 3);
  MarkerPose invalid = pose;
  invalid.valid = false;
  invalid.marker_count = 0;
  ASSERT_TRUE(MarkerPoseToFrameTransforms(invalid, kStampNs, "camera_0", &transforms));
  EXPECT_EQ(transforms.transforms_size(), 0);

  EXPECT_FALSE(MarkerPoseToFrameTransforms(pose, kStampNs, "", &transforms, &why));
  EXPECT_NE(why.find("camera frame"), std::string::npos) << why;
  MarkerPose nan_pose = pose;
  nan_pose.markers[1].X_CM.translation_m.x() = std::nan("");
  EXPECT_FALSE(MarkerPoseToFrameTransforms(nan_pose, kStampNs, "camera_0", &transforms, &why));
  EXPECT_EQ(transforms.transforms_size(), 0);
}

TEST(PoseTransforms, SensorPoseAndFramePose) {
  SensorPose sensor;
  sensor.frame.assign("left_sensor");
  sensor.base.assign("world");
  sensor.X_WS.translation_m = {0.4, 0.0, 0.3};
  sensor.X_WS.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitY()));
  foxglove::FrameTransforms transforms;
  std::string why;
  ASSERT_TRUE(SensorPoseToFrameTransforms(sensor, kStampNs, &transforms, &why)) << why;
  ASSERT_EQ(transforms.transforms_size(), 1);
  ExpectTransform(transforms.transforms(0), "world", "left_sensor", sensor.X_WS);
  sensor.valid = false;
  EXPECT_FALSE(SensorPoseToFrameTransforms(sensor, kStampNs, &transforms, &why));
  EXPECT_NE(why.find("not valid"), std::string::npos) << why;

  FramePose frame;
  frame.base.assign("world");
  frame.body.assign("gripper");
  frame.translation_m = {-1, 0.5, 2};
  frame.rotation = Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5);
  ASSERT_TRUE(FramePoseToFrameTransforms(frame, kStampNs, &transforms, &why)) << why;
  ASSERT_EQ(transforms.transforms_size(), 1);
  Pose3 expected;
  expected.rotation = frame.rotation;
  expected.translation_m = frame.translation_m;
  ExpectTransform(transforms.transforms(0), "world", "gripper", expected);
  frame.body.assign("");
  EXPECT_FALSE(FramePoseToFrameTransforms(frame, kStampNs, &transforms, &why));
  EXPECT_NE(why.find("frame names"), std::string::npos) << why;
}

TEST(PatchAnnotations, CircleNameAndWarpedOutline) {
  TrackedPatches patches;
  patches.count = 2;
  TrackedPatches::Patch& a = patches.patches[0];
  a.name.assign("left");
  a.warp = WarpKind::kTranslation;
  a.parameters = {10, 20};
  a.center_px = {10 + 15.5, 20 + 9.5};  // template 32 × 20
  a.converged = true;
  TrackedPatches::Patch& b = patches.patches[1];
  b.name.assign("right");
  b.warp = WarpKind::kSimilarity;
  b.parameters = {100, 50, std::numbers::pi / 2, 2.0};  // rotate 90°, scale 2
  b.center_px = {80, 70};
  const std::vector<TemplateSizePx> sizes = {{32, 20}, {11, 11}};
  foxglove::ImageAnnotations annotations;
  std::string why;
  ASSERT_TRUE(TrackedPatchesToImageAnnotations(patches, kStampNs, sizes, &annotations, &why))
      << why;
  ASSERT_EQ(annotations.circles_size(), 2);
  EXPECT_DOUBLE_EQ(annotations.circles(0).position().x(), 25.5 + 0.5);
  EXPECT_DOUBLE_EQ(annotations.circles(0).position().y(), 29.5 + 0.5);
  ASSERT_EQ(annotations.texts_size(), 2);
  EXPECT_EQ(annotations.texts(0).text(), "left");
  EXPECT_EQ(annotations.texts(1).text(), "right");
  ASSERT_EQ(annotations.points_size(), 2);
  const foxglove::PointsAnnotation& outline_a = annotations.points(0);
  ASSERT_EQ(outline_a.points_size(), 4);
  EXPECT_DOUBLE_EQ(outline_a.points(0).x(), 10.5);
  EXPECT_DOUBLE_EQ(outline_a.points(0).y(), 20.5);
  EXPECT_DOUBLE_EQ(outline_a.points(2).x(), 10 + 31 + 0.5);
  EXPECT_DOUBLE_EQ(outline_a.points(2).y(), 20 + 19 + 0.5);
  // Similarity: template (10, 0) → t + 2·R(90°)·(10, 0) = (100, 50) + (0, 20).
  const foxglove::PointsAnnotation& outline_b = annotations.points(1);
  EXPECT_NEAR(outline_b.points(1).x(), 100.5, 1e-9);
  EXPECT_NEAR(outline_b.points(1).y(), 70.5, 1e-9);

  // Without sizes: circles and names only.
  ASSERT_TRUE(TrackedPatchesToImageAnnotations(patches, kStampNs, {}, &annotations));
  EXPECT_EQ(annotations.circles_size(), 2);
  EXPECT_EQ(annotations.points_size(), 0);

  patches.count = TrackedPatches::kMaxPatches + 1;
  EXPECT_FALSE(TrackedPatchesToImageAnnotations(patches, kStampNs, sizes, &annotations, &why));
  EXPECT_NE(why.find("count"), std::string::npos) << why;
}

TEST(FoxgloveSerialization, RoundTripsThroughTheGeneratedClasses) {
  foxglove::RawImage image;
  ASSERT_TRUE(TactileFrameToRawImage(MakeFrame(8, 8), kStampNs, "s",
                                     {TactileImageMode::kColorMap, 100, 2}, &image));
  foxglove::RawImage image_back;
  ASSERT_TRUE(image_back.ParseFromString(image.SerializeAsString()));
  EXPECT_EQ(image_back.SerializeAsString(), image.SerializeAsString());
  EXPECT_EQ(image_back.data(), image.data());
  EXPECT_EQ(image_back.GetDescriptor()->full_name(), "foxglove.RawImage");

  foxglove::ImageAnnotations annotations;
  ASSERT_TRUE(MarkerPoseToImageAnnotations(MakeMarkerPose(), kStampNs, &annotations));
  foxglove::ImageAnnotations annotations_back;
  ASSERT_TRUE(annotations_back.ParseFromString(annotations.SerializeAsString()));
  ASSERT_EQ(annotations_back.points_size(), 2);
  EXPECT_DOUBLE_EQ(annotations_back.points(1).points(2).x(), 189.5);
  EXPECT_EQ(annotations_back.texts(1).text(), "11");

  foxglove::FrameTransforms transforms;
  ASSERT_TRUE(MarkerPoseToFrameTransforms(MakeMarkerPose(), kStampNs, "camera_0", &transforms));
  foxglove::FrameTransforms transforms_back;
  ASSERT_TRUE(transforms_back.ParseFromString(transforms.SerializeAsString()));
  ASSERT_EQ(transforms_back.transforms_size(), 4);
  EXPECT_EQ(transforms_back.transforms(3).parent_frame_id(), "world");
  EXPECT_DOUBLE_EQ(transforms_back.transforms(3).translation().z(), 3);
}

TEST(FoxgloveSchemas, FieldNumbersAreFoxglovesOwn) {
  // A sample of the published numbers, so an edit of the .proto files cannot drift.
  const auto* raw = foxglove::RawImage::descriptor();
  EXPECT_EQ(raw->FindFieldByName("timestamp")->number(), 1);
  EXPECT_EQ(raw->FindFieldByName("width")->number(), 2);
  EXPECT_EQ(raw->FindFieldByName("height")->number(), 3);
  EXPECT_EQ(raw->FindFieldByName("encoding")->number(), 4);
  EXPECT_EQ(raw->FindFieldByName("step")->number(), 5);
  EXPECT_EQ(raw->FindFieldByName("data")->number(), 6);
  EXPECT_EQ(raw->FindFieldByName("frame_id")->number(), 7);
  const auto* compressed = foxglove::CompressedImage::descriptor();
  EXPECT_EQ(compressed->FindFieldByName("data")->number(), 2);
  EXPECT_EQ(compressed->FindFieldByName("format")->number(), 3);
  EXPECT_EQ(compressed->FindFieldByName("frame_id")->number(), 4);
  const auto* annotations = foxglove::ImageAnnotations::descriptor();
  EXPECT_EQ(annotations->FindFieldByName("circles")->number(), 1);
  EXPECT_EQ(annotations->FindFieldByName("points")->number(), 2);
  EXPECT_EQ(annotations->FindFieldByName("texts")->number(), 3);
  const auto* transform = foxglove::FrameTransform::descriptor();
  EXPECT_EQ(transform->FindFieldByName("parent_frame_id")->number(), 2);
  EXPECT_EQ(transform->FindFieldByName("child_frame_id")->number(), 3);
  EXPECT_EQ(transform->FindFieldByName("translation")->number(), 4);
  EXPECT_EQ(transform->FindFieldByName("rotation")->number(), 5);
  EXPECT_EQ(foxglove::Quaternion::descriptor()->FindFieldByName("w")->number(), 4);
  EXPECT_EQ(foxglove::RawImage::descriptor()->FindFieldByName("width")->type(),
            google::protobuf::FieldDescriptor::TYPE_FIXED32);
}

}  // namespace
}  // namespace vtp::view
