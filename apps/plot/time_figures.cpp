// forces.png, errors.png, phases.png and disturbance.png: series over the log's time.
#include <algorithm>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "apps/plot/axes.h"
#include "apps/plot/figures.h"
#include "apps/plot/phase_bands.h"

namespace vtp::plot {

namespace {

constexpr int kTitleBand = 36;  // the figure title above the panels
const char* const kTimeLabel = "time since the first record [s]";

Range TimeRange(const LogData& data) { return {0, data.end_s > 0 ? data.end_s : 1.0}; }

/// The y range of `lists` (and `extra`), from 0 when `from_zero`.
Range ValueRange(const std::vector<const std::vector<Series>*>& lists, bool from_zero,
                 std::optional<double> extra = std::nullopt) {
  RangeBuilder r;
  if (from_zero) r.Include(0);
  if (extra) r.Include(*extra);
  for (const auto* list : lists) {
    for (const Series& s : *list) {
      for (const double v : s.y) r.Include(v);
    }
  }
  Range out = Normalised(r, 0.05);
  if (from_zero && r.lo >= 0) out.lo = 0;
  return out;
}

/// Draws `list` in series colours from `first_colour`, adding legend entries.
void DrawSeries(Axes& axes, const std::vector<Series>& list, std::size_t first_colour,
                std::vector<LegendEntry>& legend, bool dashed = false) {
  const auto& colours = SeriesColours();
  for (std::size_t i = 0; i < list.size(); ++i) {
    const LineStyle style{colours[(first_colour + i) % colours.size()], 2, dashed};
    axes.Line(list[i].t_s, list[i].y, style);
    legend.push_back({list[i].label, style});
  }
}

/// One time panel: bands, grid, `lists` (each list's colours continue the previous'),
/// legend, frame.
void TimePanel(cv::Mat& image, const cv::Rect& area, const LogData& data,
               const std::vector<const std::vector<Series>*>& lists, bool from_zero,
               const std::string& y_label, const std::string& title) {
  Axes axes(image, area, TimeRange(data), ValueRange(lists, from_zero));
  DrawPhaseBands(axes, PhaseSpans(data));
  axes.Grid();
  std::vector<LegendEntry> legend;
  std::size_t colour = 0;
  for (const auto* list : lists) {
    DrawSeries(axes, *list, colour, legend);
    colour += list->size();
  }
  if (legend.size() > 1) axes.Legend(legend);
  axes.Frame(kTimeLabel, y_label, title);
}

cv::Rect Below(const cv::Size& size, int top) { return {0, top, size.width, size.height - top}; }

}  // namespace

cv::Mat ForcesFigure(const LogData& data, const FigureOptions& options) {
  const std::vector<Series>& forces = data.finger_forces();
  if (forces.empty()) return {};
  const char* source = !data.plant_forces.empty()         ? "PlantTruth contact normal force"
                       : !data.contact_set_forces.empty() ? "total force of each ContactSet"
                                                          : "GripperCommand finger forces";
  const std::optional<double> fixed =
      data.desired_force.empty() ? options.desired_force_n : std::nullopt;
  cv::Mat image = NewFigure(kFigureSize, "Normal force per finger");
  Axes axes(image, Below(kFigureSize, kTitleBand), TimeRange(data),
            ValueRange({&forces, &data.desired_force}, true, fixed));
  DrawPhaseBands(axes, PhaseSpans(data));
  axes.Grid();
  std::vector<LegendEntry> legend;
  DrawSeries(axes, forces, 0, legend);
  const LineStyle desired{kBlack, 2, true};
  for (const Series& s : data.desired_force) {
    axes.Line(s.t_s, s.y, desired);
    legend.push_back({s.label + " force", desired});
  }
  if (fixed) {
    axes.HorizontalLine(*fixed, desired);
    char label[64];
    std::snprintf(label, sizeof label, "desired %.3g N (--desired-force)", *fixed);
    legend.push_back({label, desired});
  }
  if (legend.size() > 1) axes.Legend(legend);
  axes.Frame(kTimeLabel, "normal force [N]", std::string("source: ") + source);
  return image;
}

cv::Mat ErrorsFigure(const LogData& data) {
  struct Panel {
    const std::vector<Series>* list;
    const char* y_label;
    const char* title;
  };
  std::vector<Panel> panels;
  if (!data.contact_errors.empty()) {
    panels.push_back({&data.contact_errors, "contact error [mm]",
                      "tactile servo feature error dx, dy (in contact)"});
  }
  if (!data.position_errors.empty()) {
    panels.push_back({&data.position_errors, "position error [mm]",
                      "object vs grasp centre (along the closing axis) and vs its start"});
  }
  if (!data.visual_errors.empty()) {
    panels.push_back({&data.visual_errors, "visual error [px]", "image servo |e| (valid frames)"});
  }
  if (panels.empty()) return {};
  cv::Mat image = NewFigure(kFigureSize, "Errors over time");
  const int height = (kFigureSize.height - kTitleBand) / static_cast<int>(panels.size());
  for (std::size_t i = 0; i < panels.size(); ++i) {
    const cv::Rect area(0, kTitleBand + height * static_cast<int>(i), kFigureSize.width, height);
    TimePanel(image, area, data, {panels[i].list}, false, panels[i].y_label, panels[i].title);
  }
  return image;
}

cv::Mat DisturbanceFigure(const LogData& data) {
  if (data.ft_force.empty()) return {};
  cv::Mat image = NewFigure(kFigureSize, "Disturbance on the object's mount");
  TimePanel(image, Below(kFigureSize, kTitleBand), data, {&data.ft_force}, true, "force [N]",
            "norm of the tared F/T force");
  return image;
}

cv::Mat PhasesFigure(const LogData& data) {
  if (data.phases.empty()) return {};
  cv::Mat image = NewFigure(kPhasesFigureSize, "Grasp supervisor phases");
  Axes axes(image, cv::Rect(0, kTitleBand, kPhasesFigureSize.width, 150), TimeRange(data), {0, 1});
  DrawPhaseBands(axes, PhaseSpans(data));
  axes.HideYTicks();
  axes.Frame(kTimeLabel, "", "");
  constexpr int kMaxRows = 7;
  int y = kTitleBand + 150 + 22;
  const int rows = static_cast<int>(std::min<std::size_t>(data.phases.size(), kMaxRows));
  for (int i = 0; i < rows; ++i) {
    const PhaseChange& c = data.phases[static_cast<std::size_t>(i)];
    char line[256];
    std::snprintf(line, sizeof line, "%8.3f s  %s -> %s: %s", c.t_s, PhaseName(c.from).c_str(),
                  PhaseName(c.to).c_str(), c.reason.c_str());
    cv::rectangle(image, cv::Rect(40, y - 11, 14, 14), PhaseFill(c.to), cv::FILLED);
    cv::rectangle(image, cv::Rect(40, y - 11, 14, 14), kGrey, 1);
    Text(image, line, {62, y}, 0.45);
    y += 20;
  }
  if (data.phases.size() > kMaxRows) {
    Text(image, "... and " + std::to_string(data.phases.size() - kMaxRows) + " more", {62, y},
         0.45);
  }
  return image;
}

}  // namespace vtp::plot
