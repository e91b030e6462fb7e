#include "apps/plot/plot_log.h"

#include <unistd.h>

#include <filesystem>
#include <functional>
#include <system_error>

#include <opencv2/imgcodecs.hpp>

namespace vtp::plot {

namespace {

void PrepareDirectory(const std::string& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) {
    throw PlotError("cannot create the output directory " + dir + ": " + error.message());
  }
  if (!std::filesystem::is_directory(dir, error)) {
    throw PlotError("the output path " + dir + " is not a directory");
  }
  if (::access(dir.c_str(), W_OK) != 0) {
    throw PlotError("the output directory " + dir + " is not writable");
  }
}

void Write(const std::string& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    throw PlotError("cannot write " + path + ": " + e.what());
  }
  if (!ok) throw PlotError("cannot write " + path);
}

}  // namespace

PlotResult PlotLog(const PlotOptions& options) {
  const LogData data = ReadLog(options.log);
  struct Figure {
    const char* file;
    cv::Mat image;
  };
  const std::vector<Figure> figures = {
      {"forces.png", ForcesFigure(data, options.figures)},
      {"errors.png", ErrorsFigure(data)},
      {"phases.png", PhasesFigure(data)},
      {"cloud.png", CloudFigure(data)},
      {"disturbance.png", DisturbanceFigure(data)},
  };
  bool any = false;
  for (const Figure& f : figures) any = any || !f.image.empty();
  if (!any) {
    std::string streams;
    for (const std::string& s : data.streams) streams += (streams.empty() ? "" : ", ") + s;
    throw PlotError(options.log + ": nothing to plot: no stream of type PlantTruth, ContactSet, " +
                    "GripperCommand, PhaseEvent, TactileServoStatus, ServoStatus or PointCloud " +
                    "with records (streams: " + (streams.empty() ? "none" : streams) + ")");
  }
  PrepareDirectory(options.out_dir);
  PlotResult result;
  result.warnings = data.warnings;
  for (const Figure& f : figures) {
    if (f.image.empty()) continue;
    const std::string path = (std::filesystem::path(options.out_dir) / f.file).string();
    Write(path, f.image);
    result.written.push_back(path);
  }
  return result;
}

}  // namespace vtp::plot
