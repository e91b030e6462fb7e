#include "stages/tactile/piecewise_linear.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/config_error.h"
#include "stages/tactile/calibration_file.h"
#include "stages/tactile/calibration_fit.h"
#include "tests/testing/temp_path.h"

namespace vtp {
namespace {

// From the project root (where ctest runs the tests).
const std::string kDataDir = "../shared/data/tactile-pwl-calib/";

/// "{0:0,100:1}" → the curve, as tactile_filters' test initialises it.
PiecewiseLinear ParseInline(const std::string& spec) {
  std::vector<float> xs, ys;
  std::size_t pos = spec.find('{') + 1;
  while (pos < spec.size() && spec[pos] != '}') {
    const std::size_t colon = spec.find(':', pos);
    std::size_t end = spec.find_first_of(",}", colon);
    xs.push_back(std::strtof(spec.substr(pos, colon - pos).c_str(), nullptr));
    ys.push_back(std::strtof(spec.substr(colon + 1, end - colon - 1).c_str(), nullptr));
    pos = spec[end] == ',' ? end + 1 : end;
  }
  return PiecewiseLinear(xs, ys);
}

TEST(PiecewiseLinear, ReproducesTactileFiltersExpectedMaps) {
  std::ifstream csv(kDataDir + "expected_maps.csv");
  if (!csv) {
    GTEST_SKIP() << "shared data absent: " << kDataDir
                 << "expected_maps.csv not found (run from the project root with ../shared/data)";
  }
  const PiecewiseLinear trapez = ReadTactileFiltersPwl(kDataDir + "trapez.yaml");
  int rows = 0;
  std::string line;
  while (std::getline(csv, line)) {
    if (line.empty() || line[0] == '#') continue;
    // calib,input,expected — the calib may hold commas inside its braces.
    const std::size_t close = line.find('}');
    const std::size_t split = line.find(',', close == std::string::npos ? 0 : close);
    const std::string calib = line.substr(0, split);
    const std::size_t second = line.find(',', split + 1);
    const float input = std::strtof(line.substr(split + 1, second - split - 1).c_str(), nullptr);
    const float expected = std::strtof(line.substr(second + 1).c_str(), nullptr);
    const PiecewiseLinear curve = calib == "trapez.yaml" ? trapez : ParseInline(calib);
    EXPECT_FLOAT_EQ(curve.Map(input), expected) << line;
    const PiecewiseLinearIndex index(curve.xs());
    EXPECT_EQ(index.Map(curve.xs(), curve.ys(), input), curve.Map(input)) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 26);
}

TEST(PiecewiseLinear, TrapezFileRanges) {
  if (!std::filesystem::exists(kDataDir + "trapez.yaml")) {
    GTEST_SKIP() << "shared data absent: " << kDataDir << "trapez.yaml not found";
  }
  const PiecewiseLinear c = ReadTactileFiltersPwl(kDataDir + "trapez.yaml");
  EXPECT_EQ(c.size(), 4);
  EXPECT_EQ(c.input_min(), 0);
  EXPECT_EQ(c.input_max(), 3);
  EXPECT_EQ(c.output_min(), 0);
  EXPECT_EQ(c.output_max(), 1);
}

TEST(PiecewiseLinear, ClampsOutsideAndIsExactOnBreakpoints) {
  const PiecewiseLinear c({-10, 0, 50}, {3, 7, -5});
  EXPECT_EQ(c.Map(-1e9f), 3);
  EXPECT_EQ(c.Map(-10.5f), 3);
  EXPECT_EQ(c.Map(-10), 3);
  EXPECT_EQ(c.Map(0), 7);
  EXPECT_EQ(c.Map(50), -5);
  EXPECT_EQ(c.Map(51), -5);
  EXPECT_EQ(c.Map(std::numeric_limits<float>::infinity()), -5);
  EXPECT_FLOAT_EQ(c.Map(-5), 5);
  EXPECT_FLOAT_EQ(c.Map(25), 1);
  EXPECT_EQ(c.Map(std::nanf("")), 3);  // NaN never reaches the output
}

TEST(PiecewiseLinear, RejectsFewerThanTwoPoints) {
  EXPECT_THROW(PiecewiseLinear({}, {}), std::invalid_argument);
  try {
    PiecewiseLinear({0}, {0});
    FAIL() << "one point accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("at least 2"), std::string::npos) << e.what();
  }
}

TEST(PiecewiseLinear, RejectsNonMonotonicAndNonFinite) {
  EXPECT_THROW(PiecewiseLinear({0, 2, 1}, {0, 1, 2}), std::invalid_argument);
  EXPECT_THROW(PiecewiseLinear({0, 1, 1}, {0, 1, 2}), std::invalid_argument);  // repeated
  EXPECT_THROW(PiecewiseLinear({0, std::nanf("")}, {0, 1}), std::invalid_argument);
  EXPECT_THROW(PiecewiseLinear({0, 1}, {0, std::numeric_limits<float>::infinity()}),
               std::invalid_argument);
  EXPECT_THROW(PiecewiseLinear({0, 1}, {0}), std::invalid_argument);
  EXPECT_NE(PiecewiseLinearProblem(std::vector<float>{0, 2, 1}, std::vector<float>{0, 1, 2})
                .find("breakpoint 2"),
            std::string::npos);
}

TEST(PiecewiseLinear, TactileFiltersFileErrorsNameTheLine) {
  const std::string path = vtp::testing::TempPath("pwl_unsorted.yaml");
  std::ofstream(path) << "0: 0\n2: 1\n1: 1\n";
  try {
    ReadTactileFiltersPwl(path);
    FAIL() << "unsorted breakpoints accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "pwl_file");
    EXPECT_NE(std::string(e.what()).find(path + ":3:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("strictly increasing"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "5: 1\n";
  try {
    ReadTactileFiltersPwl(path);
    FAIL() << "one breakpoint accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("at least 2"), std::string::npos) << e.what();
  }
}

/// The inverse-saturation curve ToCalibrationData writes (p_sat 50 kPa, loads to 50 kPa).
PiecewiseLinear SaturationInverse(int points) {
  return SaturationInverseCurve(50e3, -2.5e3, 100e3, points);
}

/// Every value `index` maps equals MapPiecewiseLinear's to the bit: each breakpoint and the
/// floats either side of it, 20000 values spread over the range and 10 % beyond, the
/// non-finite ones and huge ones.
void ExpectSameAsSearch(const PiecewiseLinear& c) {
  const PiecewiseLinearIndex index(c.xs());
  const auto same = [&](float x) {
    const float want = MapPiecewiseLinear(c.xs(), c.ys(), x);
    const float got = index.Map(c.xs(), c.ys(), x);
    EXPECT_EQ(std::memcmp(&want, &got, sizeof want), 0) << "x = " << x;
  };
  constexpr float kInf = std::numeric_limits<float>::infinity();
  for (const float b : c.xs()) {
    same(b);
    same(std::nextafter(b, -kInf));
    same(std::nextafter(b, kInf));
  }
  const float lo = c.input_min(), hi = c.input_max(), span = hi - lo;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> spread(lo - 0.1f * span, hi + 0.1f * span);
  for (int k = 0; k < 20000; ++k) same(spread(rng));
  for (const float x : {std::nanf(""), kInf, -kInf, 1e30f, -1e30f, 0.0f, -0.0f}) same(x);
}

TEST(PiecewiseLinearIndex, MapsLikeTheSearch) {
  for (const int points : {2, 41, 161, 1001, 70000}) {
    SCOPED_TRACE(points);
    ExpectSameAsSearch(SaturationInverse(points));
  }
  ExpectSameAsSearch(PiecewiseLinear({-10, 0, 50}, {3, 7, -5}));
  // Gaps from 1e-3 to 1e6: more breakpoints to a cell than one, even at kMaxCells.
  const PiecewiseLinear clustered({0, 1e-3f, 2e-3f, 3e-3f, 1000, 1e6f}, {0, 1, 2, 3, 4, 5});
  EXPECT_EQ(PiecewiseLinearIndex(clustered.xs()).cells(), PiecewiseLinearIndex::kMaxCells);
  EXPECT_GE(PiecewiseLinearIndex(clustered.xs()).max_per_cell(), 4);
  ExpectSameAsSearch(clustered);
  // A range too narrow for float cells: one cell, a plain scan.
  const PiecewiseLinear tiny({1e-38f, 1.0000001e-38f, 1.0000002e-38f}, {0, 1, 2});
  ExpectSameAsSearch(tiny);
}

TEST(PiecewiseLinearIndex, SaturationCurveHasOneBreakpointACell) {
  // What keeps the calibration's shared curve at constant time per taxel.
  for (const int points : {41, 161}) {
    const PiecewiseLinearIndex index(SaturationInverse(points).xs());
    EXPECT_LE(index.max_per_cell(), 2) << points;
    EXPECT_LE(index.cells(), PiecewiseLinearIndex::kMaxCells) << points;
  }
}

}  // namespace
}  // namespace vtp
