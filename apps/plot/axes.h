#pragma once
/// @file
/// Axes: one plot panel drawn with OpenCV on a figure image — white background, a frame
/// with ticks and numeric tick labels, axis labels (the y label rotated), a title, data
/// as lines (solid or dashed) or dots, shaded vertical bands, and a legend.
///
/// Data is drawn into the plot rectangle only (OpenCV clips to it). Series use 8-connected,
/// non-antialiased lines, so every series keeps its exact colour on the image; text is
/// antialiased.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "apps/plot/ticks.h"

namespace vtp::plot {

/// Colours (BGR) of the series, in order, distinct on white and for common colour blindness.
const std::vector<cv::Scalar>& SeriesColours();
inline const cv::Scalar kWhite{255, 255, 255};
inline const cv::Scalar kBlack{0, 0, 0};
inline const cv::Scalar kGrey{128, 128, 128};

struct LineStyle {
  cv::Scalar colour = kBlack;
  int thickness = 2;
  bool dashed = false;
};

struct LegendEntry {
  std::string label;
  LineStyle style;
};

class Axes {
 public:
  /// A panel occupying `area` of `image`; the plot rectangle is `area` less margins for
  /// the title, labels and tick labels. The ranges are widened to whole ticks unless
  /// `equal_aspect`, which instead widens one of them so a unit is as long in x as in y.
  Axes(cv::Mat& image, const cv::Rect& area, const Range& x, const Range& y,
       bool equal_aspect = false);

  const cv::Rect& plot_rect() const { return plot_; }
  const Ticks& x_ticks() const { return x_; }
  const Ticks& y_ticks() const { return y_; }
  /// Image pixel of data point (x, y) (may lie outside the plot rectangle).
  cv::Point2d ToPixel(double x, double y) const;

  /// A filled band over x in [x0, x1] with `label` at its top when it fits. Draw bands
  /// first: later drawing covers them.
  void Band(double x0, double x1, const cv::Scalar& fill, const std::string& label);
  /// No ticks on the y axis (a timeline whose y means nothing).
  void HideYTicks() { y_.values.clear(); }
  /// Light grid lines at the ticks.
  void Grid();
  /// The frame, ticks, tick labels, axis labels and the title above the panel.
  void Frame(const std::string& x_label, const std::string& y_label, const std::string& title);
  /// The polyline through (x[i], y[i]); NaN values break it.
  void Line(const std::vector<double>& x, const std::vector<double>& y, const LineStyle& style);
  /// A horizontal line at y across the whole panel.
  void HorizontalLine(double y, const LineStyle& style);
  /// A filled dot of `radius_px` at every (x[i], y[i]).
  void Dots(const std::vector<double>& x, const std::vector<double>& y, const cv::Scalar& colour,
            int radius_px);
  /// A legend box in the plot's top-right corner.
  void Legend(const std::vector<LegendEntry>& entries);

 private:
  void Segment(cv::Mat& roi, cv::Point2d a, cv::Point2d b, const LineStyle& style,
               double& dash_phase) const;

  cv::Mat& image_;
  cv::Rect area_;
  cv::Rect plot_;
  Ticks x_;
  Ticks y_;
};

/// Draws `text` at `origin` (bottom-left of the text), `scale` of the Hershey simplex font.
void Text(cv::Mat& image, const std::string& text, cv::Point origin, double scale,
          const cv::Scalar& colour = kBlack, int thickness = 1);
/// Width and height of `text` at `scale`.
cv::Size TextSize(const std::string& text, double scale, int thickness = 1);
/// A white figure of `size` with `title` centred at its top.
cv::Mat NewFigure(const cv::Size& size, const std::string& title);

}  // namespace vtp::plot
