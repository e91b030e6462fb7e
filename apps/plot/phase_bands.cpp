#include "apps/plot/phase_bands.h"

#include <algorithm>
#include <cctype>

#include "vtp/fusion.pb.h"

namespace vtp::plot {

std::vector<PhaseSpan> PhaseSpans(const LogData& data) {
  std::vector<PhaseSpan> spans;
  if (data.phases.empty()) return spans;
  const PhaseChange& first = data.phases.front();
  if (first.from != v1::FUSION_PHASE_NONE && first.t_s > 0) {
    spans.push_back({0, first.t_s, first.from});
  }
  for (std::size_t i = 0; i < data.phases.size(); ++i) {
    const double end = i + 1 < data.phases.size() ? data.phases[i + 1].t_s
                                                  : std::max(data.end_s, data.phases[i].t_s);
    spans.push_back({data.phases[i].t_s, end, data.phases[i].to});
  }
  return spans;
}

std::string PhaseName(int phase) {
  if (!v1::FusionPhase_IsValid(phase)) return "phase " + std::to_string(phase);
  std::string name = v1::FusionPhase_Name(static_cast<v1::FusionPhase>(phase));
  constexpr std::string_view kPrefix = "FUSION_PHASE_";
  if (name.rfind(kPrefix, 0) == 0) name.erase(0, kPrefix.size());
  for (char& c : name) c = c == '_' ? ' ' : static_cast<char>(std::tolower(c));
  return name;
}

cv::Scalar PhaseFill(int phase) {
  // Pastels (BGR), light enough for the series' colours to read on them.
  static const cv::Scalar kFills[] = {{238, 238, 238}, {250, 232, 214}, {214, 240, 250},
                                      {222, 250, 222}, {240, 220, 246}, {214, 226, 252},
                                      {250, 246, 210}, {226, 236, 214}, {244, 232, 250},
                                      {212, 246, 244}, {230, 230, 230}};
  constexpr int kCount = static_cast<int>(std::size(kFills));
  const cv::Scalar& c = kFills[((phase % kCount) + kCount) % kCount];
  // Halfway to white again: bands stay a background.
  return {0.5 * (c[0] + 255), 0.5 * (c[1] + 255), 0.5 * (c[2] + 255)};
}

void DrawPhaseBands(Axes& axes, const std::vector<PhaseSpan>& spans) {
  for (const PhaseSpan& s : spans)
    axes.Band(s.t0_s, s.t1_s, PhaseFill(s.phase), PhaseName(s.phase));
}

}  // namespace vtp::plot
