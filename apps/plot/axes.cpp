#include "apps/plot/axes.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace vtp::plot {

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickScale = 0.42;
constexpr double kLabelScale = 0.5;
constexpr double kTitleScale = 0.55;
constexpr int kMarginLeft = 78;
constexpr int kMarginRight = 16;
constexpr int kMarginTop = 30;
constexpr int kMarginBottom = 48;
constexpr double kDashOn = 10;
constexpr double kDashOff = 6;
const cv::Scalar kGridColour{232, 232, 232};

// Keeps far-off points representable as the int pixels cv::line takes (it clips them).
cv::Point Clamped(const cv::Point2d& p) {
  constexpr double kLimit = 1e6;
  return {static_cast<int>(std::lround(std::clamp(p.x, -kLimit, kLimit))),
          static_cast<int>(std::lround(std::clamp(p.y, -kLimit, kLimit)))};
}

}  // namespace

const std::vector<cv::Scalar>& SeriesColours() {
  // Okabe–Ito: blue, vermillion, bluish green, orange, reddish purple, sky blue, yellow.
  static const std::vector<cv::Scalar> colours = {{178, 114, 0}, {0, 94, 213},    {115, 158, 0},
                                                  {0, 159, 230}, {167, 121, 204}, {233, 180, 86},
                                                  {66, 228, 240}};
  return colours;
}

void Text(cv::Mat& image, const std::string& text, cv::Point origin, double scale,
          const cv::Scalar& colour, int thickness) {
  cv::putText(image, text, origin, kFont, scale, colour, thickness, cv::LINE_AA);
}

cv::Size TextSize(const std::string& text, double scale, int thickness) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, scale, thickness, &baseline);
}

cv::Mat NewFigure(const cv::Size& size, const std::string& title) {
  cv::Mat image(size, CV_8UC3, kWhite);
  const cv::Size t = TextSize(title, 0.7, 2);
  Text(image, title, {std::max(4, (size.width - t.width) / 2), 8 + t.height}, 0.7, kBlack, 2);
  return image;
}

Axes::Axes(cv::Mat& image, const cv::Rect& area, const Range& x, const Range& y, bool equal_aspect)
    : image_(image), area_(area) {
  plot_ = cv::Rect(area.x + kMarginLeft, area.y + kMarginTop,
                   std::max(10, area.width - kMarginLeft - kMarginRight),
                   std::max(10, area.height - kMarginTop - kMarginBottom));
  const int x_target = std::clamp(plot_.width / 90, 3, 10);
  const int y_target = std::clamp(plot_.height / 60, 3, 8);
  if (!equal_aspect) {
    x_ = NiceTicks(x, x_target);
    y_ = NiceTicks(y, y_target);
    return;
  }
  // One data unit per the same number of pixels along both axes, the data centred.
  const double per_px = std::max(x.span() / plot_.width, y.span() / plot_.height);
  const double cx = 0.5 * (x.lo + x.hi), cy = 0.5 * (y.lo + y.hi);
  const double hx = 0.5 * per_px * plot_.width, hy = 0.5 * per_px * plot_.height;
  x_ = NiceTicks({cx - hx, cx + hx}, x_target, true);
  y_ = NiceTicks({cy - hy, cy + hy}, y_target, true);
}

cv::Point2d Axes::ToPixel(double x, double y) const {
  return {plot_.x + (x - x_.range.lo) / x_.range.span() * plot_.width,
          plot_.y + plot_.height - (y - y_.range.lo) / y_.range.span() * plot_.height};
}

void Axes::Band(double x0, double x1, const cv::Scalar& fill, const std::string& label) {
  const int left =
      std::clamp(static_cast<int>(std::lround(ToPixel(x0, 0).x)), plot_.x, plot_.x + plot_.width);
  const int right =
      std::clamp(static_cast<int>(std::lround(ToPixel(x1, 0).x)), plot_.x, plot_.x + plot_.width);
  if (right <= left) return;
  cv::rectangle(image_, cv::Rect(left, plot_.y, right - left, plot_.height), fill, cv::FILLED);
  const cv::Size t = TextSize(label, kTickScale);
  if (!label.empty() && t.width + 8 < right - left) {
    Text(image_, label, {left + 4, plot_.y + t.height + 5}, kTickScale, {70, 70, 70});
  }
}

void Axes::Grid() {
  for (const double v : x_.values) {
    const int px = static_cast<int>(std::lround(ToPixel(v, 0).x));
    cv::line(image_, {px, plot_.y}, {px, plot_.y + plot_.height}, kGridColour, 1);
  }
  for (const double v : y_.values) {
    const int py = static_cast<int>(std::lround(ToPixel(0, v).y));
    cv::line(image_, {plot_.x, py}, {plot_.x + plot_.width, py}, kGridColour, 1);
  }
}

void Axes::Frame(const std::string& x_label, const std::string& y_label, const std::string& title) {
  cv::rectangle(image_, plot_, kBlack, 1);
  const int bottom = plot_.y + plot_.height;
  int widest_y_label = 0;
  for (const double v : x_.values) {
    const int px = static_cast<int>(std::lround(ToPixel(v, 0).x));
    cv::line(image_, {px, bottom}, {px, bottom + 5}, kBlack, 1);
    const std::string s = FormatTick(v, x_.decimals);
    const cv::Size t = TextSize(s, kTickScale);
    Text(image_, s, {px - t.width / 2, bottom + 8 + t.height}, kTickScale);
  }
  for (const double v : y_.values) {
    const int py = static_cast<int>(std::lround(ToPixel(0, v).y));
    cv::line(image_, {plot_.x - 5, py}, {plot_.x, py}, kBlack, 1);
    const std::string s = FormatTick(v, y_.decimals);
    const cv::Size t = TextSize(s, kTickScale);
    widest_y_label = std::max(widest_y_label, t.width);
    Text(image_, s, {plot_.x - 8 - t.width, py + t.height / 2}, kTickScale);
  }
  const cv::Size xl = TextSize(x_label, kLabelScale);
  Text(image_, x_label, {plot_.x + (plot_.width - xl.width) / 2, bottom + 24 + xl.height},
       kLabelScale);
  if (!y_label.empty()) {
    // Written horizontally into a strip, then turned a quarter to read bottom to top.
    const cv::Size yl = TextSize(y_label, kLabelScale);
    cv::Mat strip(yl.height + 8, yl.width + 4, CV_8UC3, kWhite);
    Text(strip, y_label, {2, yl.height + 2}, kLabelScale);
    cv::Mat turned;
    cv::rotate(strip, turned, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int x = std::max(area_.x, plot_.x - 12 - widest_y_label - turned.cols);
    const int y = std::clamp(plot_.y + (plot_.height - turned.rows) / 2, 0,
                             std::max(0, image_.rows - turned.rows));
    const cv::Rect where(x, y, turned.cols, std::min(turned.rows, image_.rows - y));
    turned(cv::Rect(0, 0, where.width, where.height)).copyTo(image_(where));
  }
  const cv::Size tt = TextSize(title, kTitleScale);
  Text(image_, title, {plot_.x + (plot_.width - tt.width) / 2, plot_.y - 9}, kTitleScale);
}

void Axes::Segment(cv::Mat& roi, cv::Point2d a, cv::Point2d b, const LineStyle& style,
                   double& dash_phase) const {
  if (!style.dashed) {
    cv::line(roi, Clamped(a), Clamped(b), style.colour, style.thickness, cv::LINE_8);
    return;
  }
  const double length = std::hypot(b.x - a.x, b.y - a.y);
  double done = 0;
  while (done < length) {
    const double period_left = kDashOn + kDashOff - dash_phase;
    const double piece = std::min(period_left, length - done);
    if (dash_phase < kDashOn) {
      const double on = std::min(kDashOn - dash_phase, piece);
      const cv::Point2d p0 = a + (b - a) * (done / length);
      const cv::Point2d p1 = a + (b - a) * ((done + on) / length);
      cv::line(roi, Clamped(p0), Clamped(p1), style.colour, style.thickness, cv::LINE_8);
    }
    done += piece;
    dash_phase = std::fmod(dash_phase + piece, kDashOn + kDashOff);
  }
}

void Axes::Line(const std::vector<double>& x, const std::vector<double>& y,
                const LineStyle& style) {
  cv::Mat roi = image_(plot_);
  const cv::Point2d origin(plot_.x, plot_.y);
  double dash_phase = 0;
  const std::size_t n = std::min(x.size(), y.size());
  for (std::size_t i = 1; i < n; ++i) {
    if (!std::isfinite(x[i - 1] + y[i - 1] + x[i] + y[i])) continue;
    Segment(roi, ToPixel(x[i - 1], y[i - 1]) - origin, ToPixel(x[i], y[i]) - origin, style,
            dash_phase);
  }
  if (n == 1 && std::isfinite(x[0] + y[0])) {
    cv::circle(roi, Clamped(ToPixel(x[0], y[0]) - origin), style.thickness + 1, style.colour,
               cv::FILLED, cv::LINE_8);
  }
}

void Axes::HorizontalLine(double y, const LineStyle& style) {
  Line({x_.range.lo, x_.range.hi}, {y, y}, style);
}

void Axes::Dots(const std::vector<double>& x, const std::vector<double>& y,
                const cv::Scalar& colour, int radius_px) {
  cv::Mat roi = image_(plot_);
  const cv::Point2d origin(plot_.x, plot_.y);
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    if (!std::isfinite(x[i] + y[i])) continue;
    cv::circle(roi, Clamped(ToPixel(x[i], y[i]) - origin), radius_px, colour, cv::FILLED,
               cv::LINE_8);
  }
}

void Axes::Legend(const std::vector<LegendEntry>& entries) {
  if (entries.empty()) return;
  constexpr int kRow = 20, kSample = 28, kPad = 8;
  int widest = 0;
  for (const LegendEntry& e : entries)
    widest = std::max(widest, TextSize(e.label, kTickScale).width);
  const cv::Rect box(plot_.x + plot_.width - widest - kSample - 3 * kPad - 4, plot_.y + kPad,
                     widest + kSample + 3 * kPad, kRow * static_cast<int>(entries.size()) + kPad);
  cv::rectangle(image_, box, kWhite, cv::FILLED);
  cv::rectangle(image_, box, kGrey, 1);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const int y = box.y + kPad / 2 + kRow * static_cast<int>(i) + kRow / 2;
    double phase = 0;
    cv::Mat whole = image_;
    Segment(whole, cv::Point2d(box.x + kPad, y), cv::Point2d(box.x + kPad + kSample, y),
            entries[i].style, phase);
    Text(image_, entries[i].label, {box.x + 2 * kPad + kSample, y + 5}, kTickScale);
  }
}

}  // namespace vtp::plot
