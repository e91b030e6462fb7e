#pragma once
/// @file
/// PlotLog: every figure of docs/plot.md that a .vtlog's streams allow, as PNG files in
/// an output directory (made if missing). What `vtpipe plot` runs.

#include <string>
#include <vector>

#include "apps/plot/figures.h"

namespace vtp::plot {

struct PlotOptions {
  std::string log;      ///< the .vtlog to read
  std::string out_dir;  ///< where the PNGs go
  FigureOptions figures;
};

struct PlotResult {
  std::vector<std::string> written;   ///< paths of the PNGs, in figure order
  std::vector<std::string> warnings;  ///< damage or undecodable records in the log
};

/// Throws PlotError, naming the file or directory, when the log is missing or not a
/// .vtlog, when nothing in it can be plotted, or when the directory cannot be made or
/// written.
PlotResult PlotLog(const PlotOptions& options);

}  // namespace vtp::plot
