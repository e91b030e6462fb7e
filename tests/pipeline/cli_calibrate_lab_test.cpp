// `vtpipe calibrate --sim --lab-session [--response-table | --response-shape monotone]`: the file
// it writes is the library's lab-session fit (stages/sim/lab_calibration_session.h,
// calibration_fit.h, calibration_response_table.h), and bad mismatch parameters are clear errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <unistd.h>

#include "stages/sim/lab_calibration_session.h"
#include "stages/sim/tactile_sim_model.h"
#include "stages/tactile/calibration_file.h"
#include "stages/tactile/calibration_fit.h"
#include "stages/tactile/calibration_response_table.h"
#include "tests/testing/child_process.h"

#ifndef VTPIPE_BINARY
#error "VTPIPE_BINARY must name the vtpipe executable"
#endif

namespace vtp {
namespace {

namespace fs = std::filesystem;

class CalibrateLab : public ::testing::Test {
 protected:
  void SetUp() override { fs::create_directories(dir_); }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  testing::ChildResult Run(std::vector<std::string> args) {
    args.insert(args.begin(), VTPIPE_BINARY);
    return testing::RunChild(args, (dir_ / "child").string());
  }
  /// The session `--sim --lab-session --set nonideal=lab --set seed=3` records.
  static CalibrationRecording LabSession() {
    TactileSimParams p;
    p.mismatch.nonideal = "lab";
    p.seed = 3;
    TactileSimModel model(p);
    return RecordLabCalibration(model);
  }
  fs::path dir_ =
      fs::temp_directory_path() / ("vtp_cli_calibrate_lab_" + std::to_string(::getpid()));
};

TEST_F(CalibrateLab, WritesTheLibrarysLabSessionFitWithAndWithoutTheTable) {
  const std::string fit_path = (dir_ / "fit.yaml").string();
  const std::string table_path = (dir_ / "table.yaml").string();
  const auto a = Run({"calibrate", "--sim", "--lab-session", "--set", "nonideal=lab", "--set",
                      "seed=3", "--out", fit_path});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto b = Run({"calibrate", "--sim", "--lab-session", "--set", "nonideal=lab", "--set",
                      "seed=3", "--response-table", "--out", table_path});
  ASSERT_EQ(b.exit_code, 0) << b.err;

  const CalibrationRecording rec = LabSession();
  const CalibrationFit fit = FitCalibration(rec);
  EXPECT_EQ(ReadCalibrationFile(fit_path), ToCalibrationData(fit));
  const CalibrationData table = ReadCalibrationFile(table_path);
  const CalibrationFit tared = TareOffsets(rec, fit);  // the table is measured from the tare
  EXPECT_EQ(table, ToCalibrationDataWithTable(tared, FitResponseTable(rec, tared)));
  // The table is not the exponential curve: the sensor's tanh saturates harder.
  ASSERT_EQ(table.pwl.size(), 1u);
  EXPECT_NE(table.pwl[0]->xs(), ToCalibrationData(fit).pwl[0]->xs());
}

TEST_F(CalibrateLab, CrosstalkKernelWritesTheLibrarysKernelFit) {
  const std::string path = (dir_ / "kernel.yaml").string();
  const auto a = Run({"calibrate", "--sim", "--lab-session", "--set", "nonideal=lab", "--set",
                      "seed=3", "--crosstalk-kernel", "3", "--out", path});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.out.find("coupling kernel"), std::string::npos) << a.out;
  const CalibrationRecording rec = LabSession();
  CalibrationFitOptions options;
  options.coupling_kernel_radius_pitches = 3;
  const CalibrationData file = ReadCalibrationFile(path);
  EXPECT_EQ(file, ToCalibrationData(FitCalibration(rec, options), options));
  EXPECT_EQ(file.crosstalk_kernel.size(), 28u);
  const auto bad = Run({"calibrate", "--sim", "--crosstalk-kernel", "-1"});
  EXPECT_NE(bad.exit_code, 0);
}

TEST_F(CalibrateLab, MonotoneResponseWritesTheLibrarysMonotoneFit) {
  const std::string path = (dir_ / "monotone.yaml").string();
  const auto a = Run({"calibrate", "--sim", "--lab-session", "--set", "nonideal=lab", "--set",
                      "seed=3", "--crosstalk-kernel", "3", "--response-shape", "monotone",
                      "--response-segments", "6", "--out", path});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.out.find("monotone response, 6 segments"), std::string::npos) << a.out;
  const CalibrationRecording rec = LabSession();
  CalibrationFitOptions options;
  options.coupling_kernel_radius_pitches = 3;
  options.response_shape = ResponseShape::kMonotone;
  options.response_segments = 6;
  const CalibrationFit fit = FitCalibration(rec, options);
  const CalibrationData file = ReadCalibrationFile(path);
  EXPECT_EQ(file, ToCalibrationData(fit, options));
  // The curve is the file's shared response table, not the exponential's.
  ASSERT_EQ(file.pwl.size(), 1u);
  options.response_shape = ResponseShape::kExponential;
  EXPECT_NE(file.pwl[0]->xs(),
            ToCalibrationData(FitCalibration(rec, options), options).pwl[0]->xs());
  const auto unknown = Run({"calibrate", "--sim", "--response-shape", "spline"});
  EXPECT_NE(unknown.exit_code, 0);
  EXPECT_NE(unknown.err.find("--response-shape"), std::string::npos) << unknown.err;
  const auto both = Run({"calibrate", "--sim", "--response-shape", "monotone", "--no-saturation"});
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.err.find("contradict"), std::string::npos) << both.err;
  const auto segments = Run({"calibrate", "--sim", "--response-segments", "0"});
  EXPECT_NE(segments.exit_code, 0);
}

TEST_F(CalibrateLab, BadMismatchParametersAreClearErrors) {
  const auto r = Run({"calibrate", "--sim", "--lab-session", "--set", "hysteresis_ratio=0.9",
                      "--set", "saturation_shape=cubic"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("hysteresis_ratio = 0.9: must be in [0, 0.5]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("saturation_shape = \"cubic\": must be one of: exponential, rational, tanh"),
            std::string::npos)
      << r.err;
}

}  // namespace
}  // namespace vtp
