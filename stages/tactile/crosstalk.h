#pragma once
/// @file
/// Crosstalk between taxels: a reading is the taxel's own pressure plus a fraction of its
/// neighbours', p_measured = C·p_true, with C sparse. When C is symmetric (the usual
/// neighbour coupling) it must be positive definite, and CrosstalkSolver has CHOLMOD order
/// (AMD) and factorize C = Pᵀ·L·Lᵀ·P once (simplicial). When it is not (a scanned array's
/// ghost along its scan lines) it must be nonsingular: it is ordered by CHOLMOD's analysis
/// of the pattern of C + Cᵀ and factorized P·C·Pᵀ = L·U without pivoting (crosstalk_lu.h;
/// a coupling matrix is diagonally dominant, so the diagonal pivots are safe), which keeps
/// the factor the size of the symmetric one. Should a pivot fall below 1e-8 of its row,
/// the normal matrix CᵀC (symmetric positive definite) is factorized by CHOLMOD instead
/// and CᵀC·p_true = Cᵀ·p_measured solved: one more sparse product per frame, about twice
/// the factor, the condition number squared. Per frame it recovers p_true with one
/// forward and one back substitution on a copy of the factor, into preallocated buffers:
/// no dense inverse, no allocation.
///
/// Not cholmod_solve2 per frame: about twice as slow on a 16 × 16 array (the timing:
/// docs/tactile.md#why-these-defaults-and-what-was-tried); SolveCholmod stays as the reference the
/// tests compare with, and crosstalk_substitution.h says how the substitutions are laid out.
///
/// CHOLMOD stays out of this header (it is a private dependency of vtp::tactile).

#include <memory>
#include <span>
#include <utility>
#include <vector>

namespace vtp {

/// A sparse matrix by rows: row r holds (column, value) pairs.
using SparseRows = std::vector<std::vector<std::pair<int, double>>>;

/// One entry of C: taxel indices (row·cols + col) and the coupling: taxel i reads `value` ×
/// taxel j's pressure. In a symmetric matrix an off-diagonal entry (i, j) stands for (j, i)
/// too; a diagonal entry replaces the default 1.
struct CouplingEntry {
  int i = 0;
  int j = 0;
  double value = 0;
  bool operator==(const CouplingEntry&) const = default;
};

/// C in compressed rows, both triangles stored; used to apply coupling (tests, simulation)
/// and as the input of CrosstalkSolver.
class CouplingMatrix {
 public:
  /// C = I + ratio·(4-neighbour adjacency) on a rows × cols grid. Positive definite for
  /// |ratio| < 0.25 (diagonal dominance).
  static CouplingMatrix Neighbour(int rows, int cols, double ratio);
  /// C = I with `entries` set; `symmetric`: each off-diagonal entry sets (i, j) and (j, i),
  /// else (i, j) alone. Throws std::invalid_argument naming the entry when an index is out
  /// of range, a value is not finite, or an entry is given twice (symmetric: (i, j) and
  /// (j, i) both).
  static CouplingMatrix FromEntries(int taxels, std::span<const CouplingEntry> entries,
                                    bool symmetric = true);

  int size() const { return n_; }
  int nonzeros() const { return static_cast<int>(values_.size()); }
  /// C = Cᵀ exactly.
  bool symmetric() const;
  /// y = C·x (x and y of size(), distinct).
  void Multiply(std::span<const float> x, std::span<float> y) const;

  /// Compressed rows: row r holds columns cols()[row_start()[r] .. row_start()[r+1]).
  const std::vector<int>& row_start() const { return row_start_; }
  const std::vector<int>& columns() const { return columns_; }
  const std::vector<double>& values() const { return values_; }

 private:
  CouplingMatrix() = default;
  static CouplingMatrix FromDense(int n, SparseRows rows);
  int n_ = 0;
  std::vector<int> row_start_;
  std::vector<int> columns_;
  std::vector<double> values_;
};

/// Solves C·p_true = p_measured for a fixed C.
class CrosstalkSolver {
 public:
  /// How Solve solves.
  enum class Method {
    kCholesky,         ///< C symmetric: C = Pᵀ·L·Lᵀ·P
    kLu,               ///< C not symmetric: P·C·Pᵀ = L·U without pivoting
    kNormalEquations,  ///< C not symmetric, a diagonal pivot too small: CᵀC = Pᵀ·L·Lᵀ·P
  };

  /// Analyses and factorizes C (allocates); for a non-symmetric C also CᵀC (CHOLMOD), the
  /// reference SolveCholmod solves with. Throws std::invalid_argument when a symmetric C
  /// is not positive definite, or a general one is singular.
  explicit CrosstalkSolver(const CouplingMatrix& c);
  ~CrosstalkSolver();
  CrosstalkSolver(CrosstalkSolver&&) noexcept;
  CrosstalkSolver& operator=(CrosstalkSolver&&) noexcept;

  int size() const;
  /// Nonzeros of the factor Solve reads, L (Cholesky) or L and U (a measure of the
  /// per-frame cost).
  long factor_nonzeros() const;
  Method method() const;
  /// p_true = C⁻¹·p_measured. The spans have size() elements and may be the same.
  /// Does not allocate.
  void Solve(std::span<const float> p_measured, std::span<float> p_true);
  /// The same through cholmod_solve2 with its workspace kept between calls (no allocation
  /// either, but slower): the reference for Solve (for a non-symmetric C through CᵀC, so
  /// independent of the LU).
  void SolveCholmod(std::span<const float> p_measured, std::span<float> p_true);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vtp
