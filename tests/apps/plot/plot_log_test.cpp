// PlotLog on logs written record by record (LogWriter, the schemas' ToProto): the plant's
// truth, a point cloud and the image servo's status; and every way it refuses a log.

#include "apps/plot/plot_log.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "apps/plot/axes.h"
#include "record/log_writer.h"
#include "record/schema_set.h"
#include "schemas/fusion_convert.h"
#include "schemas/plant_convert.h"
#include "schemas/servo_convert.h"
#include "schemas/tactile_convert.h"
#include "tests/apps/plot/plot_test_util.h"
#include "tests/testing/temp_path.h"

namespace vtp::plot {
namespace {

using testing::CountColour;
using testing::CountNonWhite;
using testing::kLeftOfLegend;
using testing::ReadFigure;

/// Writes messages of several types into one .vtlog, one channel per stream.
class LogBuilder {
 public:
  LogBuilder(
      const std::string& path,
      const std::vector<std::pair<std::string, const google::protobuf::Descriptor*>>& streams) {
    std::vector<record::ChannelInfo> channels;
    std::vector<const google::protobuf::Descriptor*> types;
    for (std::size_t i = 0; i < streams.size(); ++i) {
      channels.push_back(
          {static_cast<std::uint16_t>(i), streams[i].first, streams[i].second->full_name()});
      types.push_back(streams[i].second);
    }
    writer_ = std::make_unique<record::LogWriter>(
        path, record::BuildDescriptorSet(types), channels,
        record::LogWriterOptions{4096, record::FsyncPolicy::kNever});
  }
  template <class T, class Proto>
  void Write(std::uint16_t channel, double t_s, const T& payload) {
    Proto proto;
    ToProto(payload, &proto);
    const auto stamp = static_cast<std::int64_t>(std::llround(t_s * 1e9));
    proto.mutable_header()->set_stamp_ns(stamp);
    writer_->Write(channel, stamp, proto.SerializeAsString());
  }
  void Close() { writer_->Close(); }

 private:
  std::unique_ptr<record::LogWriter> writer_;
};

PlantTruth Truth(double t) {
  PlantTruth truth;
  truth.time_s = t;
  truth.X_WT.translation_m = Eigen::Vector3d(0, 0, 0.05);
  truth.X_WO.translation_m = Eigen::Vector3d(0, 0.002 * std::sin(3 * t), 0.05 + 0.01 * t);
  truth.contacts[0].normal_force_n = std::min(1.5, 2 * t);
  truth.contacts[1].normal_force_n = std::min(1.0, 1.5 * t);
  truth.ft_force_n = Eigen::Vector3d(0.1 * std::sin(5 * t), 0.05, -0.2 * t);
  return truth;
}

PointCloud Cylinder() {
  PointCloud c;
  c.frame.assign("object");
  c.count = 200;
  for (int i = 0; i < c.count; ++i) {
    const double a = 0.05 * i, z = 0.0002 * i;
    c.points_m[static_cast<std::size_t>(i)] =
        Eigen::Vector3f(static_cast<float>(0.02 * std::cos(a)),
                        static_cast<float>(0.02 * std::sin(a)), static_cast<float>(z));
  }
  c.primitive = PointCloud::Primitive::kCylinder;
  c.primitive_parameters = {0, 0, 0, 0, 0, 1, 0.02};
  c.surface_rms_error_m = 1e-4;
  return c;
}

std::string WritePlantLog() {
  const std::string path = vtp::testing::TempPath("plant.vtlog");
  LogBuilder log(path, {{"plant.truth", v1::PlantTruth::descriptor()},
                        {"cloud.cloud", v1::PointCloud::descriptor()},
                        {"servo.status", v1::ServoStatus::descriptor()}});
  const auto cloud = std::make_unique<PointCloud>(Cylinder());
  for (int i = 0; i <= 500; ++i) {
    const double t = 0.004 * i;
    log.Write<PlantTruth, v1::PlantTruth>(0, t, Truth(t));
    if (i % 10 == 0) {
      ServoStatus s;
      s.valid = true;
      s.error_norm_px = 40 * std::exp(-t);
      log.Write<ServoStatus, v1::ServoStatus>(2, t, s);
    }
  }
  log.Write<PointCloud, v1::PointCloud>(1, 2.0, *cloud);
  log.Close();
  return path;
}

TEST(PlotLog, PlantTruthCloudAndServoStatusGiveTheirFigures) {
  const std::string log = WritePlantLog();
  const std::string out = vtp::testing::TempPath("plant_figures");
  const PlotResult result = PlotLog({log, out, {1.2}});
  const std::vector<std::string> expected = {out + "/forces.png", out + "/errors.png",
                                             out + "/cloud.png", out + "/disturbance.png"};
  EXPECT_EQ(result.written, expected);
  const auto& colours = SeriesColours();
  const cv::Mat forces = ReadFigure(out + "/forces.png", kFigureSize);
  ASSERT_FALSE(forces.empty());
  EXPECT_GT(CountColour(forces, kLeftOfLegend, colours[0]), 300);  // left finger
  EXPECT_GT(CountColour(forces, kLeftOfLegend, colours[1]), 300);  // right finger
  EXPECT_GT(CountColour(forces, kLeftOfLegend, kBlack), 200);      // --desired-force, dashed
  // Two panels: object position errors (mm, two series) over the image servo's |e| (px).
  const cv::Mat errors = ReadFigure(out + "/errors.png", kFigureSize);
  ASSERT_FALSE(errors.empty());
  const cv::Rect top(90, 70, 480, 160), bottom(90, 320, 480, 160);
  EXPECT_GT(CountColour(errors, top, colours[0]), 100);
  EXPECT_GT(CountColour(errors, top, colours[1]), 100);
  EXPECT_GT(CountColour(errors, bottom, colours[0]), 100);
  const cv::Mat cloud = ReadFigure(out + "/cloud.png", kFigureSize);
  ASSERT_FALSE(cloud.empty());
  EXPECT_GT(CountColour(cloud, {90, 90, 330, 360}, colours[0]), 500);   // x-y: the ring
  EXPECT_GT(CountColour(cloud, {570, 90, 330, 360}, colours[1]), 100);  // x-z: the axis
  const cv::Mat disturbance = ReadFigure(out + "/disturbance.png", kFigureSize);
  ASSERT_FALSE(disturbance.empty());
  EXPECT_GT(CountColour(disturbance, kLeftOfLegend, colours[0]), 300);
  EXPECT_GT(CountNonWhite(disturbance, kLeftOfLegend), 2000);
  std::filesystem::remove_all(out);
  std::filesystem::remove(log);
}

TEST(PlotLog, ADamagedTailIsAWarningAndTheRestIsPlotted) {
  const std::string log = WritePlantLog();
  const auto size = std::filesystem::file_size(log);
  std::filesystem::resize_file(log, size - 100);  // the cloud record is cut
  const std::string out = vtp::testing::TempPath("cut_figures");
  const PlotResult result = PlotLog({log, out, {}});
  ASSERT_EQ(result.warnings.size(), 1u);
  EXPECT_NE(result.warnings[0].find(log), std::string::npos) << result.warnings[0];
  EXPECT_NE(result.warnings[0].find("cut-off tail"), std::string::npos) << result.warnings[0];
  EXPECT_EQ(result.written.size(), 3u);  // no cloud.png: its record was lost
  EXPECT_FALSE(std::filesystem::exists(out + "/cloud.png"));
  std::filesystem::remove_all(out);
  std::filesystem::remove(log);
}

std::string ErrorOf(const PlotOptions& options) {
  try {
    PlotLog(options);
  } catch (const PlotError& e) {
    return e.what();
  }
  return "no error";
}

TEST(PlotLog, BadInputsAreErrorsNamingTheFile) {
  const std::string out = vtp::testing::TempPath("never");
  const std::string missing = vtp::testing::TempPath("missing.vtlog");
  EXPECT_NE(ErrorOf({missing, out, {}}).find(missing), std::string::npos);

  const std::string garbage = vtp::testing::TempPath("garbage.vtlog");
  std::ofstream(garbage) << "this is not a vtlog file at all, just text";
  const std::string bad = ErrorOf({garbage, out, {}});
  EXPECT_NE(bad.find(garbage), std::string::npos) << bad;
  EXPECT_NE(bad.find("cannot read the log"), std::string::npos) << bad;

  const std::string frames = vtp::testing::TempPath("frames.vtlog");
  {
    LogBuilder log(frames, {{"left_array.frames", v1::TactileFrame::descriptor()}});
    TactileFrame f;
    f.rows = f.cols = 2;
    log.Write<TactileFrame, v1::TactileFrame>(0, 0.1, f);
    log.Close();
  }
  const std::string nothing = ErrorOf({frames, out, {}});
  EXPECT_NE(nothing.find(frames + ": nothing to plot"), std::string::npos) << nothing;
  EXPECT_NE(nothing.find("left_array.frames (TactileFrame)"), std::string::npos) << nothing;
  EXPECT_FALSE(std::filesystem::exists(out));  // nothing made for a log it refused

  const std::string plant = WritePlantLog();
  const std::string below_a_file = garbage + "/figures";
  const std::string unwritable = ErrorOf({plant, below_a_file, {}});
  EXPECT_NE(unwritable.find("cannot create the output directory " + below_a_file),
            std::string::npos)
      << unwritable;
  for (const std::string& f : {garbage, frames, plant}) std::filesystem::remove(f);
}

#ifndef VTPIPE_BINARY
#error "VTPIPE_BINARY must name the vtpipe executable"
#endif

struct CliRun {
  int status = -1;
  std::string out, err;
};

CliRun Vtpipe(const std::string& args) {
  const std::string out = vtp::testing::TempPath("stdout"), err = vtp::testing::TempPath("stderr");
  const int raw = std::system(
      (std::string(VTPIPE_BINARY) + " " + args + " > '" + out + "' 2> '" + err + "'").c_str());
  CliRun r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream o(out), e(err);
  r.out.assign(std::istreambuf_iterator<char>(o), {});
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

TEST(PlotCli, PrintsTheFiguresItWroteOrTheErrorWithExitCode2) {
  const std::string log = WritePlantLog();
  const std::string out = vtp::testing::TempPath("cli_figures");
  const CliRun ok = Vtpipe("plot '" + log + "' --out '" + out + "' --desired-force 1.2");
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_NE(ok.out.find("wrote " + out + "/forces.png\n"), std::string::npos) << ok.out;
  EXPECT_NE(ok.out.find("wrote " + out + "/disturbance.png\n"), std::string::npos) << ok.out;
  EXPECT_TRUE(std::filesystem::exists(out + "/cloud.png"));

  const std::string missing = vtp::testing::TempPath("missing.vtlog");
  const CliRun bad = Vtpipe("plot '" + missing + "' --out '" + out + "'");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("vtpipe plot: cannot read the log: " + missing), std::string::npos)
      << bad.err;
  EXPECT_TRUE(bad.out.empty());

  const CliRun no_out = Vtpipe("plot '" + log + "'");
  EXPECT_EQ(no_out.status, 2);
  EXPECT_NE(no_out.err.find("--out"), std::string::npos) << no_out.err;
  std::filesystem::remove_all(out);
  std::filesystem::remove(log);
}

}  // namespace
}  // namespace vtp::plot
