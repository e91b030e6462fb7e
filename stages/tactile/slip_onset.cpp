#include "stages/tactile/slip_onset.h"

#include <cmath>
#include <cstdint>

namespace vtp {

OnsetFit FitOnset(const SlipVelocityEstimator& positions, double sigma_m, double k,
                  double min_speed_m_s, int min_moving_frames) {
  OnsetFit best;
  const int n = positions.size();
  if (min_moving_frames < 1 || n < min_moving_frames + 1) return best;
  // Times and positions relative to the newest sample: small numbers, no cancellation.
  std::int64_t ref_t_ns = 0;
  double ref_x = 0, ref_y = 0;
  positions.SampleAt(0, ref_t_ns, ref_x, ref_y);
  double sum_x = 0, sum_y = 0;  // over the whole window
  for (int age = 0; age < n; ++age) {
    std::int64_t t_ns = 0;
    double x = 0, y = 0;
    positions.SampleAt(age, t_ns, x, y);
    sum_x += x - ref_x;
    sum_y += y - ref_y;
  }
  const double count = n;
  // Running sums over the moving frames (ages below the kink's).
  double st = 0, stt = 0, stx = 0, sty = 0, sx = 0, sy = 0;
  for (int age = 0; age + 1 < n; ++age) {
    std::int64_t t_ns = 0;
    double x = 0, y = 0;
    positions.SampleAt(age, t_ns, x, y);
    const double t = static_cast<double>(t_ns - ref_t_ns) * 1e-9;
    x -= ref_x;
    y -= ref_y;
    st += t;
    stt += t * t;
    stx += t * x;
    sty += t * y;
    sx += x;
    sy += y;
    const int moving = age + 1;  // the kink: the sample of age `moving`
    if (moving < min_moving_frames) continue;
    std::int64_t kink_ns = 0;
    double unused_x = 0, unused_y = 0;
    positions.SampleAt(moving, kink_ns, unused_x, unused_y);
    const double kink = static_cast<double>(kink_ns - ref_t_ns) * 1e-9;
    // h = t − kink over the moving frames, 0 before: its sums from the running ones.
    const double sum_h = st - moving * kink;
    const double sum_hh = stt - 2 * kink * st + moving * kink * kink;
    const double s_hh = sum_hh - sum_h * sum_h / count;
    if (!(s_hh > 0)) continue;
    const double s_hx = (stx - kink * sx) - sum_h * sum_x / count;
    const double s_hy = (sty - kink * sy) - sum_h * sum_y / count;
    const double speed = std::hypot(s_hx, s_hy) / s_hh;
    const double threshold = std::fmax(k * sigma_m / std::sqrt(s_hh), min_speed_m_s);
    if (!(threshold > 0)) continue;
    const double ratio = speed / threshold;
    if (ratio > best.ratio) best = {ratio, moving, speed};
  }
  return best;
}

}  // namespace vtp
