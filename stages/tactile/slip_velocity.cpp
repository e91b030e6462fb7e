#include "stages/tactile/slip_velocity.h"

#include "pipeline/check.h"

namespace vtp {

SlipVelocityEstimator::SlipVelocityEstimator(int frames) : frames_(frames) {
  VTP_CHECK(frames >= 2 && frames <= kMaxFrames);
}

const SlipVelocityEstimator::Sample& SlipVelocityEstimator::At(int age) const {
  int i = newest_ - age;
  if (i < 0) i += frames_;
  return samples_[static_cast<std::size_t>(i)];
}

void SlipVelocityEstimator::Add(std::int64_t t_ns, double x_m, double y_m) {
  newest_ = newest_ + 1 >= frames_ ? 0 : newest_ + 1;
  samples_[static_cast<std::size_t>(newest_)] = {t_ns, x_m, y_m};
  if (size_ < frames_) ++size_;
}

void SlipVelocityEstimator::VelocityOver(int frames, double& vx_m_s, double& vy_m_s) const {
  vx_m_s = 0;
  vy_m_s = 0;
  const int count = frames < size_ ? frames : size_;
  if (count < 2) return;
  // Times relative to the newest sample, positions relative to it too: small numbers,
  // no cancellation.
  const Sample& ref = At(0);
  double st = 0, sx = 0, sy = 0, stt = 0, stx = 0, sty = 0;
  for (int age = 0; age < count; ++age) {
    const Sample& s = At(age);
    const double t = static_cast<double>(s.t_ns - ref.t_ns) * 1e-9;
    const double x = s.x_m - ref.x_m;
    const double y = s.y_m - ref.y_m;
    st += t;
    sx += x;
    sy += y;
    stt += t * t;
    stx += t * x;
    sty += t * y;
  }
  const double n = count;
  const double denominator = n * stt - st * st;
  if (!(denominator > 0)) return;
  vx_m_s = (n * stx - st * sx) / denominator;
  vy_m_s = (n * sty - st * sy) / denominator;
}

void SlipVelocityEstimator::SampleAt(int age, std::int64_t& t_ns, double& x_m, double& y_m) const {
  VTP_CHECK(age >= 0 && age < size_);
  const Sample& s = At(age);
  t_ns = s.t_ns;
  x_m = s.x_m;
  y_m = s.y_m;
}

double SlipVelocityEstimator::MeanIntervalOver(int frames) const {
  const int count = frames < size_ ? frames : size_;
  if (count < 2) return 0;
  return static_cast<double>(At(0).t_ns - At(count - 1).t_ns) * 1e-9 / (count - 1);
}

}  // namespace vtp
