// cloud.png: the last contact point cloud in two orthogonal projections.
#include <cstdio>

#include "apps/plot/axes.h"
#include "apps/plot/figures.h"

namespace vtp::plot {

namespace {

constexpr int kTitleBand = 56;  // title and the primitive's line

std::string PrimitiveLine(const PointCloud& c) {
  const auto& p = c.primitive_parameters;
  char line[256];
  switch (c.primitive) {
    case PointCloud::Primitive::kPlane:
      std::snprintf(line, sizeof line, "plane: normal (%.3f, %.3f, %.3f), d = %.2f mm, rms %.3f mm",
                    p[0], p[1], p[2], 1e3 * p[3], 1e3 * c.surface_rms_error_m);
      return line;
    case PointCloud::Primitive::kCylinder:
      std::snprintf(line, sizeof line,
                    "cylinder: point (%.1f, %.1f, %.1f) mm, axis (%.3f, %.3f, %.3f), "
                    "r = %.2f mm, rms %.3f mm",
                    1e3 * p[0], 1e3 * p[1], 1e3 * p[2], p[3], p[4], p[5], 1e3 * p[6],
                    1e3 * c.surface_rms_error_m);
      return line;
    case PointCloud::Primitive::kNone:
      break;
  }
  return "no primitive fitted";
}

/// One projection: the points' coordinates `a` (horizontal) and `b` (vertical), mm.
void Projection(cv::Mat& image, const cv::Rect& area, const PointCloud& c, int a, int b,
                const char* a_name, const char* b_name) {
  std::vector<double> u, v;
  RangeBuilder ru, rv;
  for (int i = 0; i < c.count; ++i) {
    const Eigen::Vector3f& p = c.points_m[static_cast<std::size_t>(i)];
    u.push_back(1e3 * p[a]);
    v.push_back(1e3 * p[b]);
    ru.Include(u.back());
    rv.Include(v.back());
  }
  Axes axes(image, area, Normalised(ru, 0.08), Normalised(rv, 0.08), true);
  axes.Grid();
  const auto& colours = SeriesColours();
  std::vector<LegendEntry> legend;
  if (c.primitive == PointCloud::Primitive::kCylinder) {
    // The axis line through the fitted point, over the cloud's extent along it.
    const auto& q = c.primitive_parameters;
    const Eigen::Vector3d point(q[0], q[1], q[2]), dir(q[3], q[4], q[5]);
    RangeBuilder along;
    for (int i = 0; i < c.count; ++i) {
      along.Include((c.points_m[static_cast<std::size_t>(i)].cast<double>() - point).dot(dir));
    }
    const Range s = Normalised(along, 0.1);
    const Eigen::Vector3d p0 = 1e3 * (point + s.lo * dir), p1 = 1e3 * (point + s.hi * dir);
    const LineStyle style{colours[1], 2, true};
    axes.Line({p0[a], p1[a]}, {p0[b], p1[b]}, style);
    legend.push_back({"fitted axis", style});
  }
  axes.Dots(u, v, colours[0], 2);
  legend.insert(legend.begin(), {std::to_string(c.count) + " points", {colours[0], 4, false}});
  axes.Legend(legend);
  axes.Frame(std::string(a_name) + " [mm]", std::string(b_name) + " [mm]",
             std::string(a_name) + "-" + b_name + " projection");
}

}  // namespace

cv::Mat CloudFigure(const LogData& data) {
  if (!data.cloud) return {};
  const PointCloud& c = *data.cloud;
  char title[160];
  std::snprintf(title, sizeof title, "Contact point cloud (%s, frame %s, %.3f s)",
                data.cloud_stream.c_str(), c.frame.c_str(), data.cloud_t_s);
  cv::Mat image = NewFigure(kFigureSize, title);
  const std::string primitive = PrimitiveLine(c);
  const cv::Size t = TextSize(primitive, 0.5);
  Text(image, primitive, {(kFigureSize.width - t.width) / 2, 48}, 0.5);
  const int half = kFigureSize.width / 2;
  const int height = kFigureSize.height - kTitleBand;
  Projection(image, {0, kTitleBand, half, height}, c, 0, 1, "x", "y");
  Projection(image, {half, kTitleBand, kFigureSize.width - half, height}, c, 0, 2, "x", "z");
  return image;
}

}  // namespace vtp::plot
