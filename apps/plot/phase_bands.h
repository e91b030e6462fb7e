#pragma once
/// @file
/// The grasp supervisor's phases over time, from its PhaseEvents: each phase spans from
/// the event that entered it to the next event (the last to the end of the log; before
/// the first event, the first event's `from` phase, unless that is NONE), drawn as
/// shaded, labelled bands.

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "apps/plot/axes.h"
#include "apps/plot/log_data.h"

namespace vtp::plot {

struct PhaseSpan {
  double t0_s = 0;
  double t1_s = 0;
  int phase = 0;  ///< a vtp.v1.FusionPhase value
};

/// The spans of `data.phases` over [0, data.end_s].
std::vector<PhaseSpan> PhaseSpans(const LogData& data);
/// "make contact" for FUSION_PHASE_MAKE_CONTACT; "phase N" for an unknown value.
std::string PhaseName(int phase);
/// A light fill, one per phase (series drawn over it stay readable).
cv::Scalar PhaseFill(int phase);
/// Every span as a band of `axes` (call before drawing the data).
void DrawPhaseBands(Axes& axes, const std::vector<PhaseSpan>& spans);

}  // namespace vtp::plot
