#pragma once
/// @file
/// What inverse-compositional Gauss–Newton precomputes once per template and pyramid level
/// (Baker & Matthews 2004, §3.2): the template's values, its steepest-descent images
/// ∇T · ∂W/∂p and the inverse of the Gauss–Newton Hessian Σ SDᵀ SD.

#include <vector>

#include <Eigen/Core>

#include "stages/vision/vision_types.h"

namespace vtp::ssd {

struct SsdTemplateLevel {
  int width = 0;                           ///< grid columns at this level
  int height = 0;                          ///< grid rows
  WarpKind kind = WarpKind::kTranslation;  ///< the warp estimated at this level
  int parameter_count = 0;
  std::vector<float> values;  ///< width × height; the mean removed when normalizing
  /// parameter_count steepest-descent images of width × height, one after the other.
  std::vector<float> steepest_descent;
  /// The inverse Hessian (the leading parameter_count block is used).
  Eigen::Matrix<double, 8, 8> hessian_inverse = Eigen::Matrix<double, 8, 8>::Zero();
  double mean = 0;    ///< of the raw values
  double stddev = 0;  ///< of the raw values
};

/// Fills `out` from `bordered`, the template sampled on a (width + 2) × (height + 2) grid
/// (one pixel of border for central-difference gradients), centred on the template centre
/// in the level's pixels. Returns false when the patch has too little texture for the warp
/// (a near-singular Hessian, or a mean squared gradient below one grey level per pixel).
bool BuildTemplateLevel(WarpKind kind, const float* bordered, int width, int height, bool normalize,
                        SsdTemplateLevel& out);

}  // namespace vtp::ssd
