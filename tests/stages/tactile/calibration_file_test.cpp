#include "stages/tactile/calibration_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "pipeline/config_error.h"
#include "tests/testing/temp_path.h"

namespace vtp {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = vtp::testing::TempPath(name);
  std::ofstream(path) << text;
  return path;
}

const std::string kHeader =
    "format: vtpipe-taxel-calibration\n"  // line 1
    "version: 1\n"                        // 2
    "sensor_id: 7\n"                      // 3
    "rows: 2\n"                           // 4
    "cols: 3\n";                          // 5

/// Reading `body` (after the header) fails at line `line` with `problem` in the message.
void ExpectError(const std::string& body, int line, const std::string& problem) {
  const std::string path = Write("bad_calibration.yaml", kHeader + body);
  try {
    ReadCalibrationFile(path);
    ADD_FAILURE() << "accepted:\n" << body;
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.field(), "calibration");
    EXPECT_NE(what.find(path + ":" + std::to_string(line) + ":"), std::string::npos)
        << "expected line " << line << " in: " << what;
    EXPECT_NE(what.find(problem), std::string::npos) << "expected '" << problem << "' in: " << what;
  }
}

TEST(CalibrationFile, ReadsEveryField) {
  const std::string path = Write("good_calibration.yaml", kHeader +
                                                              "gain_pa_per_count:\n"
                                                              "  - [1, 2, 3]\n"
                                                              "  - [4, 5, 6]\n"
                                                              "offset_counts: 100\n"
                                                              "pwl: {0: 0, 10: 100, 20: 150}\n"
                                                              "dead: [[1, 2], [0, 0]]\n"
                                                              "crosstalk: {ratio: 0.05}\n");
  const CalibrationData d = ReadCalibrationFile(path);
  EXPECT_EQ(d.sensor_id, 7u);
  EXPECT_EQ(d.rows, 2);
  EXPECT_EQ(d.cols, 3);
  EXPECT_EQ(d.gain_pa_per_count, (std::vector<double>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(d.offset_counts, std::vector<double>(6, 100));
  ASSERT_EQ(d.pwl.size(), 1u);
  EXPECT_EQ(d.pwl[0]->xs(), (std::vector<float>{0, 10, 20}));
  EXPECT_EQ(d.dead, (std::vector<int>{0, 5}));
  EXPECT_EQ(d.crosstalk_ratio, 0.05);
  EXPECT_TRUE(d.has_crosstalk());
}

TEST(CalibrationFile, FlatListAndDefaults) {
  const std::string path =
      Write("flat_calibration.yaml", kHeader + "gain_pa_per_count: [1, 2, 3, 4, 5, 6]\n");
  const CalibrationData d = ReadCalibrationFile(path);
  EXPECT_EQ(d.gain_pa_per_count[5], 6);
  EXPECT_EQ(d.offset_counts, std::vector<double>(6, 0));
  EXPECT_TRUE(d.pwl.empty());
  EXPECT_FALSE(d.has_crosstalk());
}

TEST(CalibrationFile, MissingTaxelsNameTheLine) {
  ExpectError("gain_pa_per_count: [1, 2, 3, 4, 5]\n", 6, "has 5 values, expected rows·cols = 6");
  ExpectError("gain_pa_per_count:\n  - [1, 2, 3]\n  - [4, 5]\n", 8, "row 1 has 2 values");
  ExpectError("offset_counts:\n  - [1, 2, 3]\n", 7, "has 1 rows, expected rows = 2");
  ExpectError("pwl: [{0: 0, 1: 1}]\n", 6, "pwl has 1 curves, expected rows·cols = 6");
}

TEST(CalibrationFile, WrongDimensionsNameTheLine) {
  const std::string path = Write("dims.yaml",
                                 "format: vtpipe-taxel-calibration\nversion: 1\nsensor_id: 0\n"
                                 "rows: 0\ncols: 3\n");
  try {
    ReadCalibrationFile(path);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":4:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rows = 0: must be in 1..1024"), std::string::npos)
        << e.what();
  }
  ExpectError("dead: [[2, 0]]\n", 6, "dead row = 2: must be in 0..1");
}

TEST(CalibrationFile, NonMonotonicBreakpointsNameTheLine) {
  ExpectError("pwl:\n  0: 0\n  10: 1\n  5: 2\n", 9, "strictly increasing");
  ExpectError("pwl: {0: 0}\n", 6, "at least 2 breakpoints");
}

TEST(CalibrationFile, NaNAndNonNumbersNameTheLine) {
  ExpectError("gain_pa_per_count: [1, 2, .nan, 4, 5, 6]\n", 6, "must be finite");
  ExpectError("offset_counts: [1, 2, 3, 4, 5, abc]\n", 6, "must be a number, got 'abc'");
  ExpectError("pwl: {0: 0, 1: .nan}\n", 6, "must be finite");
  ExpectError("gain_pa_per_count: 0\n", 6, "is 0");
}

TEST(CalibrationFile, StructureErrorsNameTheLine) {
  ExpectError("color: blue\n", 6, "unknown key 'color'");
  ExpectError("crosstalk: {ratio: 0.3}\n", 6, "must be in [0, 0.25)");
  ExpectError("crosstalk: {ratio: 0.1, triplets: []}\n", 6, "exactly one of");
  ExpectError("crosstalk:\n  triplets:\n    - [0, 1, 0.1]\n    - [1, 0, 0.1]\n", 9, "again");
  ExpectError("crosstalk:\n  triplets:\n    - [0, 6, 0.1]\n", 8, "must be in 0..5");
  ExpectError("crosstalk:\n  triplets: [[0, 1, 2.0]]\n", 7, "not symmetric positive definite");
  ExpectError("crosstalk: {ratio: 0.1, symmetric: false}\n", 6, "applies to triplets");
  ExpectError("crosstalk: {symmetric: maybe, triplets: [[0, 1, 0.1]]}\n", 6, "true or false");
  ExpectError("crosstalk:\n  symmetric: false\n  triplets:\n    - [0, 1, 0.1]\n    - [0, 1, 0.1]\n",
              10, "again");
  ExpectError("crosstalk:\n  symmetric: false\n  triplets: [[1, 1, 0], [1, 0, 1]]\n", 7,
              "singular");

  const std::string missing =
      Write("missing.yaml", "format: vtpipe-taxel-calibration\nversion: 1\n");
  try {
    ReadCalibrationFile(missing);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(missing + ":1:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing required key 'sensor_id'"), std::string::npos);
  }
  const std::string newer = Write("newer.yaml", "format: vtpipe-taxel-calibration\nversion: 2\n");
  EXPECT_THROW(ReadCalibrationFile(newer), ConfigError);
  const std::string other = Write("other.yaml", "format: opencv\nversion: 1\n");
  EXPECT_THROW(ReadCalibrationFile(other), ConfigError);
}

TEST(CalibrationFile, CrosstalkKernelErrorsNameTheFieldAndLine) {
  ExpectError("crosstalk: {ratio: 0.1, kernel: [[0, 1, 0.1]]}\n", 6, "exactly one of");
  ExpectError("crosstalk: {kernel: []}\n", 6, "non-empty list");
  ExpectError("crosstalk: {kernel: 0.1}\n", 6, "non-empty list");
  ExpectError("crosstalk:\n  kernel:\n    - [0, 1]\n", 8, "must be [drow, dcol, value]");
  ExpectError("crosstalk:\n  kernel:\n    - [2, 0, 0.1]\n", 8, "drow = 2: must be in -1..1");
  ExpectError("crosstalk:\n  kernel:\n    - [0, -3, 0.1]\n", 8, "dcol = -3: must be in -2..2");
  ExpectError("crosstalk:\n  kernel:\n    - [0, 1.5, 0.1]\n", 8, "dcol must be an integer");
  ExpectError("crosstalk:\n  kernel:\n    - [0, 0, 0.1]\n", 8, "offset (0, 0)");
  ExpectError("crosstalk:\n  kernel:\n    - [0, 1, 0.1]\n    - [0, 1, 0.2]\n", 9,
              "offset (0, 1) again");
  ExpectError("crosstalk:\n  kernel:\n    - [0, 1, .nan]\n", 8, "must be finite");
  ExpectError("crosstalk:\n  kernel:\n    - [0, 1, 0.6]\n    - [1, 0, -0.5]\n", 8, "sum to 1.1");
  ExpectError("crosstalk: {symmetric: false, kernel: [[0, 1, 0.1]]}\n", 6, "applies to triplets");
}

TEST(CalibrationFile, CrosstalkKernelRoundTripsAndExpandsOnTheArray) {
  CalibrationData d = IdentityCalibration(3, 4, 5);
  d.crosstalk_kernel = {{0, -1, 0.05}, {0, 1, 0.03}, {1, 1, 0.005}, {-2, 0, 1.0 / 300}};
  const std::string path = vtp::testing::TempPath("kernel.yaml");
  WriteCalibrationFile(path, d);
  const CalibrationData back = ReadCalibrationFile(path);
  EXPECT_EQ(back, d);
  ASSERT_TRUE(back.has_crosstalk());
  // C·e_j: column j of C, each taxel i reading c × taxel i + (drow, dcol) where on the array.
  const CouplingMatrix c = back.Coupling();
  EXPECT_FALSE(c.symmetric());
  std::vector<float> unit(12, 0.0f), out(12, 0.0f);
  unit[5] = 1;  // row 1, col 1
  c.Multiply(unit, out);
  EXPECT_FLOAT_EQ(out[5], 1.0f);
  EXPECT_FLOAT_EQ(out[6], 0.05f);   // (1, 2) reads (1, 1) one column back
  EXPECT_FLOAT_EQ(out[4], 0.03f);   // (1, 0) reads (1, 1) one column on
  EXPECT_FLOAT_EQ(out[0], 0.005f);  // (0, 0) reads (1, 1)
  EXPECT_FLOAT_EQ(out[9], 0.0f);    // (2, 1) would read (0, 1) with drow −2: not (1, 1)
  EXPECT_EQ(c.nonzeros(), 12 + 9 + 9 + 6 + 4);  // the diagonal, then each tap on the array
  CalibrationData both = d;
  both.crosstalk_ratio = 0.01;
  EXPECT_THROW(WriteCalibrationFile(path, both), ConfigError);
}

TEST(CalibrationFile, UnreadableAndSyntaxErrors) {
  try {
    ReadCalibrationFile("/nonexistent/left.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/left.yaml: cannot read the file");
  }
  const std::string path = Write("syntax.yaml", kHeader + "gain_pa_per_count: [1, 2\n");
  try {
    ReadCalibrationFile(path);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("YAML syntax error"), std::string::npos) << e.what();
  }
}

TEST(CalibrationFile, WriteThenReadGivesItBack) {
  CalibrationData d = IdentityCalibration(3, 4, 42);
  for (int i = 0; i < d.taxels(); ++i) {
    d.gain_pa_per_count[static_cast<std::size_t>(i)] = 10.0 / 3.0 + 0.1 * i;
    d.offset_counts[static_cast<std::size_t>(i)] = 100.25 + 1e-9 * i;
  }
  d.pwl.assign(static_cast<std::size_t>(d.taxels()), std::nullopt);
  d.pwl[1] = PiecewiseLinear({0, 0.1f, 1000}, {0, 1.0f / 3.0f, 7e4f});
  d.pwl[11] = PiecewiseLinear({-1, 1}, {-2, 2});
  d.dead = {2, 7};
  d.crosstalk_triplets = {{0, 1, 0.03}, {5, 6, 1.0 / 7.0}, {3, 3, 1.5}};
  const std::string path = vtp::testing::TempPath("round_trip.yaml");
  WriteCalibrationFile(path, d);
  EXPECT_EQ(ReadCalibrationFile(path), d);

  CalibrationData ghost = d;  // one-sided entries: (0, 1) and (1, 0) differ
  ghost.crosstalk_symmetric = false;
  ghost.crosstalk_triplets = {{1, 0, 0.06}, {0, 1, 0.03}, {4, 5, 0.02}};
  WriteCalibrationFile(path, ghost);
  EXPECT_EQ(ReadCalibrationFile(path), ghost);
  EXPECT_FALSE(ghost.Coupling().symmetric());

  CalibrationData shared = IdentityCalibration(2, 2, 1);
  shared.pwl = {PiecewiseLinear({0, 100}, {0, 1})};
  shared.crosstalk_ratio = 0.01;
  WriteCalibrationFile(path, shared);
  EXPECT_EQ(ReadCalibrationFile(path), shared);
}

TEST(CalibrationFile, WriterRejectsInconsistentData) {
  CalibrationData d = IdentityCalibration(2, 2);
  d.gain_pa_per_count.pop_back();
  EXPECT_THROW(WriteCalibrationFile(vtp::testing::TempPath("x.yaml"), d), ConfigError);
  EXPECT_THROW(WriteCalibrationFile("/nonexistent/dir/x.yaml", IdentityCalibration(1, 1)),
               ConfigError);
}

}  // namespace
}  // namespace vtp
