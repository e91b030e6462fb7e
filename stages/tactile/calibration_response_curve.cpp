#include "stages/tactile/calibration_response_curve.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace vtp {

MonotoneResponseCurve::MonotoneResponseCurve(double knot_spacing, std::vector<double> slopes)
    : spacing_(knot_spacing), slopes_(std::move(slopes)) {
  if (!(spacing_ > 0) || !std::isfinite(spacing_)) {
    throw std::invalid_argument("monotone response: knot spacing must be positive and finite");
  }
  if (slopes_.size() < 2) {
    throw std::invalid_argument("monotone response: needs at least 2 knots (1 segment)");
  }
  for (std::size_t k = 0; k < slopes_.size(); ++k) {
    if (!(slopes_[k] > 0) || !std::isfinite(slopes_[k])) {
      throw std::invalid_argument("monotone response: slope " + std::to_string(k) +
                                  " must be positive and finite");
    }
  }
  cumulative_.assign(slopes_.size(), 0.0);
  for (std::size_t k = 1; k < slopes_.size(); ++k) {
    cumulative_[k] = cumulative_[k - 1] + spacing_ * (slopes_[k - 1] + slopes_[k]) / 2;
  }
}

int MonotoneResponseCurve::Segment(double q) const {
  const double j = std::floor(q / spacing_);
  // Compared as a double: a huge (or NaN) q must not reach the int conversion.
  return j < segments() ? static_cast<int>(j) : segments();
}

double MonotoneResponseCurve::Value(double q) const {
  if (q <= 0) return slopes_.front() * q;
  const int j = Segment(q);
  if (j == segments()) return cumulative_.back() + slopes_.back() * (q - range());
  const auto jz = static_cast<std::size_t>(j);
  const double u = q - j * spacing_;
  return cumulative_[jz] + slopes_[jz] * u +
         (slopes_[jz + 1] - slopes_[jz]) * u * u / (2 * spacing_);
}

double MonotoneResponseCurve::Slope(double q) const {
  if (q <= 0) return slopes_.front();
  const int j = Segment(q);
  if (j == segments()) return slopes_.back();
  const auto jz = static_cast<std::size_t>(j);
  const double t = (q - j * spacing_) / spacing_;
  return slopes_[jz] + (slopes_[jz + 1] - slopes_[jz]) * t;
}

void MonotoneResponseCurve::SlopeDerivatives(double q, std::vector<double>& d) const {
  const int k_max = segments();
  d.assign(slopes_.size(), 0.0);
  if (q <= 0) {
    d[0] = q;
    return;
  }
  const int j = Segment(q);
  // R(q_j) = Σ_{m<j} h·(s_m + s_{m+1})/2: h/2 for the two ends, h for the knots between.
  for (int m = 0; m <= j; ++m) {
    const bool end = m == 0 || m == j;
    d[static_cast<std::size_t>(m)] = j == 0 ? 0.0 : (end ? spacing_ / 2 : spacing_);
  }
  const auto jz = static_cast<std::size_t>(j);
  const double u = q - j * spacing_;
  if (j == k_max) {
    d[jz] += u;  // past the last knot: s_K·(q − q_K)
    return;
  }
  d[jz] += u - u * u / (2 * spacing_);
  d[jz + 1] += u * u / (2 * spacing_);
}

}  // namespace vtp
