#pragma once
/// @file
/// ContactSegmenter: the connected regions of a taxel grid above a threshold, with the
/// pressure moments of each, in one row-major pass over runs of taxels above threshold
/// (a bit mask per row, 4 taxels per SSE compare; a run's moments are summed in
/// registers and its label joined to those above it by union-find; moments are
/// additive, so each provisional label accumulates its own and the roots absorb theirs
/// at the end). Only taxels above threshold are written, and cleared again on the next
/// call. All scratch is sized at construction for `max_taxels`; Segment() never
/// allocates. It knows nothing of noise, hysteresis or identities:
/// ContactFeatureExtractor builds those on top.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "stages/tactile/tactile_frame.h"

namespace vtp {

/// Which neighbours join a taxel to a region.
enum class Connectivity : std::uint8_t { kFour = 4, kEight = 8 };

/// One connected region. Coordinates are in taxel units: x along columns, y along rows,
/// the centre of taxel (0, 0) at the origin.
struct ContactSegment {
  double sum_pa = 0;  ///< Σ p over the region's taxels
  double x = 0;       ///< pressure-weighted centroid (columns)
  double y = 0;       ///< pressure-weighted centroid (rows)
  double mu20 = 0;    ///< central second moments Σ p·dx² / Σ p, etc. (taxel²)
  double mu11 = 0;
  double mu02 = 0;
  float peak_pa = 0;  ///< largest value in the region
  std::int32_t taxels = 0;

  /// Eigenvalues of the central second moments, major ≥ minor ≥ 0 (taxel²).
  double major_moment() const { return 0.5 * (mu20 + mu02) + half_moment_gap(); }
  double minor_moment() const { return std::max(0.0, 0.5 * (mu20 + mu02) - half_moment_gap()); }
  /// Direction of the major axis from +x, in [−π/2, π/2] (rad).
  double major_axis_rad() const { return 0.5 * std::atan2(2 * mu11, mu20 - mu02); }
  /// Half the difference of those eigenvalues.
  double half_moment_gap() const {
    const double half_diff = 0.5 * (mu20 - mu02);
    return std::sqrt(half_diff * half_diff + mu11 * mu11);
  }
};

/// Consecutive taxels of one row above threshold. `padded` indexes the padded label grid
/// (one border taxel on every side: (row + 1)·(cols + 2) + col + 1).
struct TaxelRun {
  std::int32_t padded = 0;
  std::int32_t length = 0;
  std::int32_t label = 0;  ///< provisional label (ContactSegmenter::SegmentOf gives the region)
};

class ContactSegmenter {
 public:
  /// Scratch for grids of up to `max_taxels` taxels, of any shape.
  explicit ContactSegmenter(int max_taxels);

  /// Segments the taxels of `grid` whose value is strictly above `threshold_pa` (NaN is
  /// never above). Returns the number of regions, in order of their first taxel in
  /// row-major order. The grid must have 1..max_taxels taxels (checked: abort).
  int Segment(const TaxelGrid& grid, float threshold_pa, Connectivity connectivity);

  std::span<const ContactSegment> segments() const {
    return {segments_.data(), static_cast<std::size_t>(segment_count_)};
  }
  /// The taxels above the threshold as runs along rows, in row-major order.
  std::span<const TaxelRun> runs() const {
    return {runs_.data(), static_cast<std::size_t>(run_count_)};
  }
  /// The region of a run of the last Segment.
  int SegmentOf(const TaxelRun& run) const {
    return final_of_[static_cast<std::size_t>(run.label)];
  }
  /// The provisional label at padded index `padded` after Segment, 0 below threshold;
  /// SegmentOfLabel maps it to its region.
  std::int32_t LabelAt(std::int32_t padded) const {
    return labels_[static_cast<std::size_t>(padded)];
  }
  int SegmentOfLabel(std::int32_t label) const {
    return final_of_[static_cast<std::size_t>(label)];
  }
  /// The region of padded index `padded` after Segment, or -1 below threshold.
  int SegmentAt(std::int32_t padded) const {
    const std::int32_t label = LabelAt(padded);
    return label == 0 ? -1 : SegmentOfLabel(label);
  }
  /// Padded index of a grid taxel, for the grid last segmented.
  std::int32_t PaddedIndex(int row, int col) const { return (row + 1) * padded_cols_ + col + 1; }
  int max_taxels() const { return max_taxels_; }

 private:
  /// Raw (uncentred) moment sums of one provisional label, about the grid origin.
  struct Sums {
    double s = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
    float peak = 0;
    std::int32_t taxels = 0;
  };

  std::int32_t Find(std::int32_t label);
  std::int32_t Union(std::int32_t a, std::int32_t b);

  int max_taxels_;
  int padded_cols_ = 0;
  int padded_rows_ = 0;
  std::vector<std::int32_t> labels_;    // padded grid of provisional labels, 0 = below
  std::vector<std::int32_t> parent_;    // union-find over provisional labels (1-based)
  std::vector<std::int32_t> final_of_;  // provisional label → region index
  std::vector<Sums> sums_;              // per provisional label
  std::vector<TaxelRun> runs_;
  std::vector<ContactSegment> segments_;
  std::vector<std::uint64_t> row_bits_;  // one row's taxels above threshold, 64 per word
  int run_count_ = 0;
  int segment_count_ = 0;
};

}  // namespace vtp
