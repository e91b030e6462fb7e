#pragma once
/// @file
/// The figures of `vtpipe plot` (docs/plot.md), each made from LogData alone. A figure
/// whose streams the log lacks comes back empty (no pixels): it is not written.

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "apps/plot/log_data.h"

namespace vtp::plot {

/// Size of every figure but phases.png.
inline const cv::Size kFigureSize{960, 540};
/// Size of phases.png (a timeline and the list of changes).
inline const cv::Size kPhasesFigureSize{960, 360};

struct FigureOptions {
  /// Desired normal force, N, drawn when no GripperCommand carries one.
  std::optional<double> desired_force_n;
};

/// forces.png: normal force per finger over time, the desired force dashed, phase bands.
cv::Mat ForcesFigure(const LogData& data, const FigureOptions& options);
/// errors.png: one panel per kind of error present (contact error, object position
/// error, mm; visual error, px) over time, phase bands.
cv::Mat ErrorsFigure(const LogData& data);
/// phases.png: the phase timeline and the list of changes with their reasons.
cv::Mat PhasesFigure(const LogData& data);
/// disturbance.png: the norm of the mount's F/T force over time.
cv::Mat DisturbanceFigure(const LogData& data);
/// cloud.png: the last PointCloud in x–y and x–z (mm, equal aspect), the fitted
/// primitive's parameters in the title.
cv::Mat CloudFigure(const LogData& data);

}  // namespace vtp::plot
