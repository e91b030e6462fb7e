#include "stages/tactile/optical_sensor.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <vector>

#include "pipeline/config_error.h"

namespace vtp {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool ParseDouble(std::string_view s, double& out) {
  s = Trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto result = std::from_chars(s.data(), s.data() + s.size(), out);
  return result.ec == std::errc() && result.ptr == s.data() + s.size() && std::isfinite(out);
}

}  // namespace

bool OpticalSensorParams::LayoutIsComputable() const {
  return (layout == "rings" || layout == "hex" || layout == "grid") && count >= 1 &&
         count <= kMaxOpticalElements && std::isfinite(spacing_px) && spacing_px > 0;
}

bool OpticalSensorParams::ElementsInsideImage() const {
  if (!LayoutIsComputable()) return true;
  const OpticalLayout sites(*this);
  for (int i = 0; i < sites.count(); ++i) {
    const Eigen::Vector2d& c = sites.centre_px(i);
    if (!(c.x() >= 0 && c.y() >= 0 && c.x() <= image_width_px - 1 &&
          c.y() <= image_height_px - 1)) {
      return false;
    }
  }
  return true;
}

bool OpticalSensorParams::ElementsOnDome() const {
  if (!LayoutIsComputable() || !(dome_radius_px >= 0)) return true;
  const OpticalLayout sites(*this);
  const Eigen::Vector2d centre(centre_x_px, centre_y_px);
  for (int i = 0; i < sites.count(); ++i) {
    if (!(dome_radius_px == 0 || (sites.centre_px(i) - centre).norm() <= dome_radius_px + 1e-9)) {
      return false;
    }
  }
  return true;
}

bool OpticalMaterialFunctionIsValid(std::string_view text) {
  try {
    OpticalMaterialFunction::Parse(text, "material_breakpoints");
    return true;
  } catch (const ConfigError&) {
    return false;
  }
}

OpticalMaterialFunction OpticalMaterialFunction::Parse(std::string_view text,
                                                       const std::string& field) {
  OpticalMaterialFunction f;
  const std::string value(text);
  std::string_view rest = text;
  while (!Trim(rest).empty()) {
    const std::size_t comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
    const std::size_t colon = item.find(':');
    double x = 0, y = 0;
    Require(colon != std::string_view::npos && ParseDouble(item.substr(0, colon), x) &&
                ParseDouble(item.substr(colon + 1), y),
            field, "\"" + value + "\"",
            "each breakpoint is 'P:F' (two numbers), got '" + std::string(Trim(item)) + "'");
    Require(f.size_ < kMaxPoints, field, "\"" + value + "\"", "at most 16 breakpoints");
    if (f.size_ == 0) {
      Require(x == 0 && y == 0, field, "\"" + value + "\"", "the first breakpoint must be 0:0");
    } else {
      const std::size_t prev = static_cast<std::size_t>(f.size_ - 1);
      Require(x > f.x_[prev] && y > f.y_[prev], field, "\"" + value + "\"",
              "breakpoints must strictly increase in both P and F");
    }
    f.x_[static_cast<std::size_t>(f.size_)] = x;
    f.y_[static_cast<std::size_t>(f.size_)] = y;
    ++f.size_;
  }
  Require(f.size_ >= 2, field, "\"" + value + "\"", "needs at least two breakpoints");
  return f;
}

double OpticalMaterialFunction::Interpolate(const std::array<double, kMaxPoints>& from,
                                            const std::array<double, kMaxPoints>& to, int n,
                                            double v) {
  // Segment k spans from[k]..from[k+1]; below the first and above the last the end
  // segments are extended.
  int k = 0;
  while (k + 2 < n && v > from[static_cast<std::size_t>(k + 1)]) ++k;
  const std::size_t a = static_cast<std::size_t>(k);
  const double t = (v - from[a]) / (from[a + 1] - from[a]);
  return to[a] + t * (to[a + 1] - to[a]);
}

double OpticalMaterialFunction::Eval(double x) const { return Interpolate(x_, y_, size_, x); }
double OpticalMaterialFunction::Inverse(double y) const { return Interpolate(y_, x_, size_, y); }

OpticalLayoutKind ParseOpticalLayoutKind(const std::string& name) {
  if (name == "rings") return OpticalLayoutKind::kRings;
  if (name == "hex") return OpticalLayoutKind::kHex;
  if (name == "grid") return OpticalLayoutKind::kGrid;
  Require(false, "layout", "\"" + name + "\"", "must be rings, hex or grid");
  return OpticalLayoutKind::kRings;
}

OpticalLayout::OpticalLayout(const OpticalSensorParams& p) : count_(p.count) {
  const Eigen::Vector2d centre(p.centre_x_px, p.centre_y_px);
  const double s = p.spacing_px;
  switch (ParseOpticalLayoutKind(p.layout)) {
    case OpticalLayoutKind::kRings: {
      centre_px_[0] = centre;
      int placed = 1;
      for (int ring = 1; placed < count_; ++ring) {
        const int n = std::min(8 * ring, count_ - placed);
        for (int j = 0; j < n; ++j) {
          const double angle = 2 * M_PI * j / n;
          centre_px_[Index(placed++)] =
              centre + ring * s * Eigen::Vector2d(std::cos(angle), std::sin(angle));
        }
      }
      break;
    }
    case OpticalLayoutKind::kHex: {
      // Lattice points i·a1 + j·a2, ordered by distance (rounded, so that equal rings
      // compare equal), then by angle from +x in [0, 2π).
      struct Site {
        long long distance_key;
        double angle;
        Eigen::Vector2d offset;
      };
      std::vector<Site> sites;
      const Eigen::Vector2d a1(s, 0), a2(0.5 * s, 0.5 * std::sqrt(3.0) * s);
      for (int i = -9; i <= 9; ++i) {
        for (int j = -9; j <= 9; ++j) {
          const Eigen::Vector2d o = i * a1 + j * a2;
          double angle = std::atan2(o.y(), o.x());
          if (angle < 0) angle += 2 * M_PI;
          if (o.norm() < 1e-9 * s) angle = 0;
          sites.push_back({std::llround(o.squaredNorm() / (s * s) * 1e6), angle, o});
        }
      }
      std::sort(sites.begin(), sites.end(), [](const Site& a, const Site& b) {
        return a.distance_key != b.distance_key ? a.distance_key < b.distance_key
                                                : a.angle < b.angle;
      });
      for (int i = 0; i < count_; ++i) centre_px_[Index(i)] = centre + sites[Index(i)].offset;
      break;
    }
    case OpticalLayoutKind::kGrid: {
      const int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(count_))));
      const int rows = (count_ + cols - 1) / cols;
      for (int i = 0; i < count_; ++i) {
        centre_px_[Index(i)] =
            centre + s * Eigen::Vector2d(i % cols - 0.5 * (cols - 1), i / cols - 0.5 * (rows - 1));
      }
      break;
    }
  }
  // On a hemisphere seen along its axis, an element at image radius r sits at polar
  // angle θ with sin θ = r / R.
  for (int i = 0; i < count_; ++i) {
    const Eigen::Vector2d d = centre_px_[Index(i)] - centre;
    const double r = d.norm();
    Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
    if (p.dome_radius_px > 0 && r > 0) {
      const double sin_theta = std::min(r / p.dome_radius_px, 1.0);
      const double cos_theta = std::sqrt(1 - sin_theta * sin_theta);
      n = Eigen::Vector3d(sin_theta * d.x() / r, sin_theta * d.y() / r, cos_theta);
    }
    normal_S_[Index(i)] = n;
  }
}

double OpticalLayout::MinDistancePx() const {
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i < count_; ++i) {
    for (int j = i + 1; j < count_; ++j) {
      best = std::min(best, (centre_px_[Index(i)] - centre_px_[Index(j)]).norm());
    }
  }
  return best;
}

}  // namespace vtp
