#pragma once
/// @file
/// TriangularSubstitution: one of CrosstalkSolver's two substitutions (crosstalk.h), with
/// each row's coefficients stored as runs over consecutive unknowns.
///
/// Row r computes y[r] = y[r]·s_r − Σ v·y[other], its coefficients already divided by the
/// row's diagonal. The solve is bound by latency: a row of a postordered factor very
/// often reads the rows just before it (the elimination tree's chains, and the dense
/// triangles of its supernodes), and a value read back from memory right after it was
/// stored costs the store-to-load forwarding on top of the arithmetic (16 × 16: about 11
/// cycles a row, y[r − 2] through memory to y[r]). So the last three results stay in
/// registers: the coefficients on the three unknowns just before r in the pass's order
/// (r − 1, r − 2, r − 3 forward; r + 1, r + 2, r + 3 backward) are kept apart, zero when
/// the row does not read them, and subtracted last, r − 1's last of all; the rest is a
/// dot product over (index, value) entries, padded with zeros to an even length (index n
/// reads y[n] = 0) and summed in two interleaved sums, earliest unknowns first.
///
/// The order of the subtractions differs from one dot product over every entry: the
/// result agrees with it to a few units in the last place of double, below what the
/// float the solver returns shows (on the tests' and the bench's matrices every output is
/// the same to the bit as before this layout).

#include <span>
#include <utility>
#include <vector>

namespace vtp {

class TriangularSubstitution {
 public:
  using Rows = std::vector<std::vector<std::pair<int, double>>>;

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
