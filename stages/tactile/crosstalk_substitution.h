#pragma once
/// @file
/// TriangularSubstitution: one of CrosstalkSolver's two substitutions (crosstalk.h), laid
/// out for the per-frame solve.
///
/// Row r computes y[r] = y[r]·s_r − Σ v·y[other], its coefficients already divided by the
/// row's diagonal. A row of a postordered factor very often reads the rows just before it
/// (the elimination tree's chains, and the dense triangles of its supernodes), and a
/// value read back from memory right after it was stored pays the store-to-load
/// forwarding on top of the arithmetic. So the last three results stay in registers: the
/// coefficients on the three unknowns just before r in the pass's order (r − 1, r − 2,
/// r − 3 forward; r + 1, r + 2, r + 3 backward) are kept apart, zero when the row does not
/// read them, and subtracted last, r − 1's last of all. The rest is a dot product over
/// (index, value) entries, padded with zeros to an even length (index n reads y[n] = 0),
/// earliest unknowns first, in two sums: the two lanes of an SSE2 register, y gathered
/// into them by two 8-byte loads (a 16-byte load cannot take its value from two recent
/// 8-byte stores). The forward pass gathers its right-hand side through the
/// permutation, the backward pass scatters its results: no separate permutation loops.
/// Timings and what was tried: docs/tactile.md#why-these-defaults-and-what-was-tried.
///
/// The order of the subtractions differs from one dot product over every entry: the
/// result agrees with it to a few units in the last place of double, below what the float
/// the solver returns shows.

#include <span>
#include <vector>

#include "stages/tactile/crosstalk.h"

namespace vtp {

class TriangularSubstitution {
 public:
  using Rows = SparseRows;

  TriangularSubstitution() = default;
  /// `rows[r]`: (other unknown, coefficient) of row r, each other unknown before r in the
  /// pass's order (`forward`: smaller indices, the rows run upward; else larger, the rows
  /// run downward). Row r's coefficients and its own value are multiplied by `scale[r]`.
  TriangularSubstitution(const Rows& rows, const std::vector<double>& scale, bool forward);

  /// Forward pass, its right-hand side gathered: y[r] starts as b[perm[r]]·scale[r].
  /// `y` has n + 1 values, y[n] = 0 (and stays 0).
  void Forward(std::span<const float> b, const int* perm, double* y) const;
  void Forward(std::span<const double> b, const int* perm, double* y) const;
  /// Backward pass in place on y (the forward result), each result also scattered to
  /// x[perm[r]] as float.
  void Backward(double* y, const int* perm, std::span<float> x) const;

  /// Unknowns kept in registers between rows.
  static constexpr int kWindow = 3;

 private:
  template <class In, bool kScatter>
  void RunRows(const In* in, const int* perm, double* y, float* out) const;

  int n_ = 0;
  bool forward_ = true;
  // By row in the pass's order (r = k forward, n − 1 − k backward): its own scale, its
  // coefficients on the kWindow unknowns before it, and its other entries.
  std::vector<double> own_scale_;
  std::vector<double> link_;
  std::vector<int> start_, index_;
  std::vector<double> value_;
};

}  // namespace vtp
