#include "stages/tactile/crosstalk.h"
#include "stages/tactile/crosstalk_substitution.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace vtp {
namespace {

/// A smooth bump plus noise-free texture: a "true" pressure field.
std::vector<float> TruePressure(int rows, int cols) {
  std::vector<float> p(static_cast<std::size_t>(rows * cols));
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> texture(0, 500);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double dx = c - 0.4 * cols, dy = r - 0.6 * rows;
      p[static_cast<std::size_t>(r * cols + c)] =
          static_cast<float>(2e4 * std::exp(-(dx * dx + dy * dy) / 8.0)) + texture(rng);
    }
  }
  return p;
}

void ExpectRecovered(const CouplingMatrix& c, const std::vector<float>& truth) {
  std::vector<float> measured(truth.size()), recovered(truth.size());
  c.Multiply(truth, measured);
  CrosstalkSolver solver(c);
  solver.Solve(measured, recovered);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_NEAR(recovered[i], truth[i], 1e-4 * std::abs(truth[i]) + 1e-6) << "taxel " << i;
  }
}

TEST(CouplingMatrix, NeighbourStructure) {
  const CouplingMatrix c = CouplingMatrix::Neighbour(3, 4, 0.1);
  EXPECT_EQ(c.size(), 12);
  // 12 diagonal + 2·(3·3 horizontal + 2·4 vertical) neighbour pairs.
  EXPECT_EQ(c.nonzeros(), 12 + 2 * (9 + 8));
  std::vector<float> x(12, 0), y(12);
  x[5] = 1;  // row 1, col 1: four neighbours
  c.Multiply(x, y);
  EXPECT_FLOAT_EQ(y[5], 1);
  EXPECT_FLOAT_EQ(y[1], 0.1f);
  EXPECT_FLOAT_EQ(y[4], 0.1f);
  EXPECT_FLOAT_EQ(y[6], 0.1f);
  EXPECT_FLOAT_EQ(y[9], 0.1f);
  EXPECT_FLOAT_EQ(y[0], 0);
}

TEST(CrosstalkSolver, RecoversTruePressureNeighbourCoupling) {
  for (const auto& [rows, cols] : {std::pair{16, 16}, std::pair{32, 32}, std::pair{5, 9}}) {
    ExpectRecovered(CouplingMatrix::Neighbour(rows, cols, 0.2), TruePressure(rows, cols));
  }
}

TEST(CrosstalkSolver, RecoversTruePressureGeneralCoupling) {
  const int rows = 8, cols = 8, n = rows * cols;
  std::vector<CouplingEntry> entries;
  for (int i = 0; i < n; ++i) {
    entries.push_back({i, i, 1.0 + 0.01 * (i % 5)});
    if (i + 1 < n) entries.push_back({i, i + 1, 0.08});
    if (i + 9 < n) entries.push_back({i + 9, i, 0.05});  // diagonal neighbour, either order
    if (i + 17 < n) entries.push_back({i, i + 17, 0.02});
  }
  ExpectRecovered(CouplingMatrix::FromEntries(n, entries), TruePressure(rows, cols));
}

/// 4-neighbour coupling plus a one-sided ghost of the taxel one column back (a row-scanned
/// array), as non-symmetric entries.
CouplingMatrix ScanGhost(int rows, int cols, double ratio, double ghost) {
  std::vector<CouplingEntry> entries;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int i = r * cols + c;
      if (c > 0) entries.push_back({i, i - 1, ratio + ghost});
      if (c + 1 < cols) entries.push_back({i, i + 1, ratio});
      if (r > 0) entries.push_back({i, i - cols, ratio});
      if (r + 1 < rows) entries.push_back({i, i + cols, ratio});
    }
  }
  return CouplingMatrix::FromEntries(rows * cols, entries, false);
}

TEST(CrosstalkSolver, RecoversTruePressureNonSymmetricCoupling) {
  for (const auto& [rows, cols] : {std::pair{16, 16}, std::pair{5, 9}}) {
    const CouplingMatrix c = ScanGhost(rows, cols, 0.03, 0.05);
    EXPECT_FALSE(c.symmetric());
    const CrosstalkSolver solver(c);
    EXPECT_EQ(solver.method(), CrosstalkSolver::Method::kLu);
    // The LU keeps the factor near the size of the symmetric coupling's Cholesky factor.
    const CrosstalkSolver symmetric(CouplingMatrix::Neighbour(rows, cols, 0.03));
    EXPECT_LE(solver.factor_nonzeros(), 2 * symmetric.factor_nonzeros());
    ExpectRecovered(c, TruePressure(rows, cols));
  }
  using Method = CrosstalkSolver::Method;
  EXPECT_TRUE(CouplingMatrix::Neighbour(4, 4, 0.1).symmetric());
  EXPECT_EQ(CrosstalkSolver(CouplingMatrix::Neighbour(4, 4, 0.1)).method(), Method::kCholesky);
  // The same entries given one-sided both ways make a symmetric matrix: solved by Cholesky.
  const std::vector<CouplingEntry> both = {{0, 1, 0.1}, {1, 0, 0.1}};
  EXPECT_EQ(CrosstalkSolver(CouplingMatrix::FromEntries(3, both, false)).method(),
            Method::kCholesky);
}

TEST(CrosstalkSolver, FallsBackToNormalEquationsWithoutADiagonalPivot) {
  // Nonsingular but with a zero diagonal: [[0, 1, 0], [1, 0, 0.5], [0, 0.2, 1]] needs
  // pivoting, so the solver takes the normal equations, and still recovers x.
  const std::vector<CouplingEntry> entries = {{0, 0, 0.0}, {0, 1, 1.0}, {1, 0, 1.0},
                                              {1, 1, 0.0}, {1, 2, 0.5}, {2, 1, 0.2}};
  const CouplingMatrix c = CouplingMatrix::FromEntries(3, entries, false);
  CrosstalkSolver solver(c);
  EXPECT_EQ(solver.method(), CrosstalkSolver::Method::kNormalEquations);
  const std::vector<float> truth = {100, 250, 40};
  std::vector<float> measured(3), recovered(3);
  c.Multiply(truth, measured);
  solver.Solve(measured, recovered);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(recovered[i], truth[i], 1e-4 * truth[i]);
}

TEST(CrosstalkSolver, NonSymmetricSolveAgreesWithCholmodAndIsInPlace) {
  const CouplingMatrix c = ScanGhost(12, 20, 0.05, 0.1);
  CrosstalkSolver solver(c);
  const std::vector<float> truth = TruePressure(12, 20);
  std::vector<float> measured(truth.size()), ours(truth.size()), cholmod(truth.size());
  c.Multiply(truth, measured);
  for (int k = 0; k < 3; ++k) {
    solver.Solve(measured, ours);
    solver.SolveCholmod(measured, cholmod);
    for (std::size_t i = 0; i < truth.size(); ++i) {
      EXPECT_NEAR(ours[i], cholmod[i], 1e-6 * std::abs(cholmod[i]));
    }
  }
  std::vector<float> p = measured;
  solver.Solve(p, p);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_NEAR(p[i], truth[i], 1e-4 * truth[i]);
}

TEST(CrosstalkSolver, RejectsSingularNonSymmetricMatrices) {
  // Taxel 1 reads exactly taxel 0 (and not itself): C is singular.
  const std::vector<CouplingEntry> singular = {{1, 1, 0.0}, {1, 0, 1.0}};
  try {
    CrosstalkSolver solver(CouplingMatrix::FromEntries(3, singular, false));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
  }
}

TEST(CrosstalkSolver, SolvesInPlaceAndRepeatedly) {
  const CouplingMatrix c = CouplingMatrix::Neighbour(16, 16, 0.1);
  CrosstalkSolver solver(c);
  const std::vector<float> truth = TruePressure(16, 16);
  std::vector<float> p(truth.size());
  for (int k = 0; k < 3; ++k) {
    c.Multiply(truth, p);
    solver.Solve(p, p);
    for (std::size_t i = 0; i < p.size(); ++i) EXPECT_NEAR(p[i], truth[i], 1e-4 * truth[i]);
  }
  EXPECT_EQ(solver.size(), 256);
  EXPECT_GT(solver.factor_nonzeros(), 256);
}

TEST(CrosstalkSolver, AgreesWithCholmodSolve) {
  const CouplingMatrix c = CouplingMatrix::Neighbour(12, 20, 0.2);
  CrosstalkSolver solver(c);
  const std::vector<float> truth = TruePressure(12, 20);
  std::vector<float> measured(truth.size()), ours(truth.size()), cholmod(truth.size());
  c.Multiply(truth, measured);
  for (int k = 0; k < 3; ++k) {  // repeatedly: cholmod_solve2 reuses its workspace
    solver.Solve(measured, ours);
    solver.SolveCholmod(measured, cholmod);
    for (std::size_t i = 0; i < truth.size(); ++i) {
      EXPECT_NEAR(ours[i], cholmod[i], 1e-6 * std::abs(cholmod[i]));
    }
  }
}

TEST(CrosstalkSolver, RejectsIndefiniteMatrices) {
  EXPECT_THROW(CrosstalkSolver(CouplingMatrix::Neighbour(4, 4, 0.5)), std::invalid_argument);
  const std::vector<CouplingEntry> bad = {{0, 1, 1.5}};
  EXPECT_THROW(CrosstalkSolver(CouplingMatrix::FromEntries(2, bad)), std::invalid_argument);
}

TEST(CouplingMatrix, RejectsBadEntries) {
  const std::vector<CouplingEntry> out_of_range = {{0, 4, 0.1}};
  EXPECT_THROW(CouplingMatrix::FromEntries(4, out_of_range), std::invalid_argument);
  const std::vector<CouplingEntry> twice = {{0, 1, 0.1}, {1, 0, 0.1}};
  EXPECT_THROW(CouplingMatrix::FromEntries(4, twice), std::invalid_argument);
  const std::vector<CouplingEntry> one_sided_twice = {{0, 1, 0.1}, {0, 1, 0.2}};
  EXPECT_THROW(CouplingMatrix::FromEntries(4, one_sided_twice, false), std::invalid_argument);
  EXPECT_NO_THROW(CouplingMatrix::FromEntries(4, twice, false));  // (0, 1) and (1, 0) apart
  const std::vector<CouplingEntry> nan = {{0, 1, std::nan("")}};
  EXPECT_THROW(CouplingMatrix::FromEntries(4, nan), std::invalid_argument);
}

/// Random sparse triangular rows (dense near the diagonal, where the substitution keeps
/// results in registers, sparse with gaps further away) against the textbook loop.
TEST(TriangularSubstitution, MatchesPlainSubstitutionBothWays) {
  constexpr int n = 60;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> coefficient(-0.05, 0.05), scale_of(0.5, 1.5);
  std::bernoulli_distribution near(0.7), far(0.15);
  std::vector<int> perm(n);
  for (int i = 0; i < n; ++i) perm[static_cast<std::size_t>(i)] = (i * 7) % n;  // 7 ⟂ 60
  std::vector<float> b(n);
  for (auto& v : b) v = static_cast<float>(coefficient(rng) * 1e4);
  for (const bool forward : {true, false}) {
    TriangularSubstitution::Rows rows(n);
    std::vector<double> scale(n);
    for (int r = 0; r < n; ++r) {
      scale[static_cast<std::size_t>(r)] = scale_of(rng);
      for (int o = 0; o < n; ++o) {
        const int distance = forward ? r - o : o - r;
        if (distance <= 0 || !(distance <= 3 ? near(rng) : far(rng))) continue;
        rows[static_cast<std::size_t>(r)].emplace_back(o, coefficient(rng));
      }
    }
    const TriangularSubstitution pass(rows, scale, forward);
    std::vector<double> y(n + 1, 0.0), expected(n);
    std::vector<float> x(n);
    if (forward) {
      pass.Forward(b, perm.data(), y.data());
    } else {
      for (int r = 0; r < n; ++r) y[static_cast<std::size_t>(r)] = b[static_cast<std::size_t>(r)];
      pass.Backward(y.data(), perm.data(), x);
    }
    for (int k = 0; k < n; ++k) {
      const int r = forward ? k : n - 1 - k;
      const auto ur = static_cast<std::size_t>(r);
      double sum = (forward ? b[static_cast<std::size_t>(perm[ur])] : b[ur]) * scale[ur];
      for (const auto& [o, v] : rows[ur])
        sum -= v * scale[ur] * expected[static_cast<std::size_t>(o)];
      expected[ur] = sum;
    }
    for (int r = 0; r < n; ++r) {
      const auto ur = static_cast<std::size_t>(r);
      EXPECT_NEAR(y[ur], expected[ur], 1e-9 * std::abs(expected[ur]) + 1e-9) << "row " << r;
      if (!forward) {
        EXPECT_EQ(x[static_cast<std::size_t>(perm[ur])], static_cast<float>(y[ur]));
      }
    }
    EXPECT_EQ(y[n], 0.0);
  }
}

}  // namespace
}  // namespace vtp
