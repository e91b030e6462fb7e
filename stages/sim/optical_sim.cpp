#include "stages/sim/optical_sim.h"

#include <algorithm>
#include <cmath>

namespace vtp {

OpticalSimModel::OpticalSimModel(const OpticalSimParams& p)
    : p_(p),
      layout_(p.sensor),
      material_(
          OpticalMaterialFunction::Parse(p.sensor.material_breakpoints, "material_breakpoints")),
      random_(static_cast<std::uint64_t>(p.seed)),
      period_s_(p.rest_s + p.press_s + p.hold_s + p.shear_s + p.slip_s + p.release_s) {
  const std::size_t n = static_cast<std::size_t>(p.sensor.image_width_px) *
                        static_cast<std::size_t>(p.sensor.image_height_px);
  signal_.assign(n, 0.0f);
  scratch_.assign(n, 0.0f);
  if (p.blur_px > 0) {
    const int radius = static_cast<int>(std::ceil(3 * p.blur_px));
    double total = 0;
    for (int k = -radius; k <= radius; ++k) {
      kernel_.push_back(static_cast<float>(std::exp(-0.5 * k * k / (p.blur_px * p.blur_px))));
      total += kernel_.back();
    }
    for (float& w : kernel_) w = static_cast<float>(w / total);
  }
}

double OpticalSimModel::SpotAreaPx2(double normal_n) const {
  if (normal_n <= 0) return 0;
  const double pixel_area_m2 = p_.sensor.pixel_size_m * p_.sensor.pixel_size_m;
  return material_.Inverse(normal_n) / (p_.sensor.c_v * p_.spot_grey * pixel_area_m2);
}

OpticalTruth::Phase OpticalSimModel::ScriptedLoad(double t_s, OpticalLoad& load) const {
  using Phase = OpticalTruth::Phase;
  const double tau = std::fmod(std::max(t_s, 0.0), period_s_);
  const double ends[] = {p_.rest_s, p_.press_s, p_.hold_s, p_.shear_s, p_.slip_s, p_.release_s};
  int phase = 0;
  double start = 0;
  while (phase < 5 && tau >= start + ends[phase]) start += ends[phase++];
  const double into = ends[phase] > 0 ? (tau - start) / ends[phase] : 1.0;
  double level = 0, shear = 0, slipped_m = 0;
  switch (static_cast<Phase>(phase)) {
    case Phase::kRest:
      break;
    case Phase::kPress:
      level = into;
      break;
    case Phase::kHold:
      level = 1;
      break;
    case Phase::kShear:
      level = 1;
      shear = into;
      break;
    case Phase::kSlip:
      level = 1;
      shear = 1;
      slipped_m = p_.slip_speed_m_s * (tau - start);
      break;
    case Phase::kRelease:
      level = 1 - into;
      shear = 1;
      slipped_m = p_.slip_speed_m_s * p_.slip_s;
      break;
  }
  const Eigen::Vector2d contact(p_.sensor.centre_x_px + p_.contact_x_px,
                                p_.sensor.centre_y_px + p_.contact_y_px);
  const Eigen::Vector2d direction(std::cos(p_.shear_direction_rad),
                                  std::sin(p_.shear_direction_rad));
  for (int i = 0; i < layout_.count(); ++i) {
    const double d = (layout_.centre_px(i) - contact).norm() / p_.footprint_radius_px;
    const double weight = level * std::max(0.0, 1 - d * d);
    OpticalLoad::Element& e = load.elements[static_cast<std::size_t>(i)];
    e = {};
    if (weight <= 0) continue;
    e.normal_n = weight * p_.peak_force_n;
    e.shear_x_n = shear * weight * p_.peak_shear_n * direction.x();
    e.shear_y_n = shear * weight * p_.peak_shear_n * direction.y();
    e.slip_x_m = slipped_m * direction.x();
    e.slip_y_m = slipped_m * direction.y();
    e.slipping = static_cast<Phase>(phase) == Phase::kSlip && p_.slip_speed_m_s > 0;
  }
  return static_cast<Phase>(phase);
}

namespace {

/// ∫ sqrt(r² − X²) dX over [a, b] ∩ [−r, r].
double ChordIntegral(double a, double b, double r) {
  a = std::clamp(a, -r, r);
  b = std::clamp(b, -r, r);
  if (b <= a) return 0;
  const auto antiderivative = [r](double x) {
    return 0.5 * (x * std::sqrt(std::max(0.0, r * r - x * x)) +
                  r * r * std::asin(std::clamp(x / r, -1.0, 1.0)));
  };
  return antiderivative(b) - antiderivative(a);
}

/// Area of the disc of radius r at the origin below the line Y = y, for X in [x0, x1].
double AreaBelow(double x0, double x1, double y, double r) {
  // Per X the chord is [−h, h], h = sqrt(r² − X²); below y lies clamp(y, −h, h) + h of it,
  // and clamp(y, −h, h) = sign(y)·min(|y|, h), where h ≥ |y| for |X| ≤ sqrt(r² − y²).
  const double ay = std::abs(y);
  double min_part = 0;
  if (ay >= r) {
    min_part = ChordIntegral(x0, x1, r);
  } else {
    const double w = std::sqrt(r * r - ay * ay);
    min_part = ChordIntegral(x0, std::min(x1, -w), r) +
               ay * std::max(0.0, std::min(x1, w) - std::max(x0, -w)) +
               ChordIntegral(std::max(x0, w), x1, r);
  }
  return (y >= 0 ? min_part : -min_part) + ChordIntegral(x0, x1, r);
}

/// Exact area of the disc of radius r at the origin inside [x0, x1] × [y0, y1].
double DiscRectangleArea(double x0, double x1, double y0, double y1, double r) {
  return AreaBelow(x0, x1, y1, r) - AreaBelow(x0, x1, y0, r);
}

}  // namespace

void OpticalSimModel::DrawSpot(double cx, double cy, double area_px2) {
  // Each pixel gets the exact area of the disc that covers it, so the pixels of a spot
  // sum to its area whatever its size and sub-pixel position.
  const double r = std::sqrt(area_px2 / M_PI);
  const int width = p_.sensor.image_width_px;
  const int height = p_.sensor.image_height_px;
  const int x0 = std::max(0, static_cast<int>(std::floor(cx - r - 1)));
  const int x1 = std::min(width - 1, static_cast<int>(std::ceil(cx + r + 1)));
  const int y0 = std::max(0, static_cast<int>(std::floor(cy - r - 1)));
  const int y1 = std::min(height - 1, static_cast<int>(std::ceil(cy + r + 1)));
  const double inner = r - M_SQRT2 / 2;  // a pixel centred within this is fully covered
  const double outer = r + M_SQRT2 / 2;  // and one beyond this is not covered at all
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const double dx = x - cx, dy = y - cy;
      const double d = std::hypot(dx, dy);
      if (d >= outer) continue;
      const double coverage =
          d <= inner ? 1.0 : DiscRectangleArea(dx - 0.5, dx + 0.5, dy - 0.5, dy + 0.5, r);
      signal_[static_cast<std::size_t>(y * width + x)] +=
          static_cast<float>(p_.spot_grey * coverage);
    }
  }
}

void OpticalSimModel::Blur() {
  // Separable, zero outside the image.
  const int width = p_.sensor.image_width_px;
  const int height = p_.sensor.image_height_px;
  const int radius = static_cast<int>(kernel_.size() / 2);
  for (int y = 0; y < height; ++y) {
    const float* in = &signal_[static_cast<std::size_t>(y * width)];
    float* out = &scratch_[static_cast<std::size_t>(y * width)];
    for (int x = 0; x < width; ++x) {
      float acc = 0;
      const int k0 = std::max(-radius, -x), k1 = std::min(radius, width - 1 - x);
      for (int k = k0; k <= k1; ++k)
        acc += kernel_[static_cast<std::size_t>(k + radius)] * in[x + k];
      out[x] = acc;
    }
  }
  for (int y = 0; y < height; ++y) {
    const int k0 = std::max(-radius, -y), k1 = std::min(radius, height - 1 - y);
    float* out = &signal_[static_cast<std::size_t>(y * width)];
    for (int x = 0; x < width; ++x) out[x] = 0;
    for (int k = k0; k <= k1; ++k) {
      const float w = kernel_[static_cast<std::size_t>(k + radius)];
      const float* in = &scratch_[static_cast<std::size_t>((y + k) * width)];
      for (int x = 0; x < width; ++x) out[x] += w * in[x];
    }
  }
}

void OpticalSimModel::Render(const OpticalLoad& load, GreyImage& image, OpticalTruth& truth) {
  const int width = p_.sensor.image_width_px;
  const int height = p_.sensor.image_height_px;
  std::fill(signal_.begin(), signal_.end(), 0.0f);
  truth.count = layout_.count();
  truth.max_force_element = -1;
  double best_n = 0;
  for (int i = 0; i < layout_.count(); ++i) {
    const OpticalLoad::Element& l = load.elements[static_cast<std::size_t>(i)];
    OpticalTruth::Element& t = truth.elements[static_cast<std::size_t>(i)];
    const double k = p_.sensor.shear_stiffness_n_m;
    const double s = p_.sensor.pixel_size_m;
    t.normal_n = std::max(0.0, l.normal_n);
    t.shear_x_n = l.shear_x_n;
    t.shear_y_n = l.shear_y_n;
    t.centre_x_px = layout_.centre_px(i).x() + (l.shear_x_n / k + l.slip_x_m) / s;
    t.centre_y_px = layout_.centre_px(i).y() + (l.shear_y_n / k + l.slip_y_m) / s;
    t.slipping = l.slipping;
    const double area_px2 = SpotAreaPx2(t.normal_n);
    t.radius_px = std::sqrt(area_px2 / M_PI);
    if (area_px2 <= 0) continue;
    DrawSpot(t.centre_x_px, t.centre_y_px, area_px2);
    if (t.normal_n > best_n) {
      best_n = t.normal_n;
      truth.max_force_element = i;
    }
  }
  if (!kernel_.empty()) Blur();

  image.camera_id = static_cast<std::uint32_t>(p_.camera_id);
  image.width = width;
  image.height = height;
  const double ramp_per_px = width > 1 ? p_.background_ramp_grey / (width - 1) : 0.0;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const std::size_t k = static_cast<std::size_t>(y * width + x);
      double v = p_.background_grey + ramp_per_px * x + signal_[k];
      if (p_.noise_grey > 0) v += p_.noise_grey * random_.Gaussian();
      image.pixels[k] = static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0) + 0.5);
    }
  }
}

void OpticalSimModel::Render(double t_s, GreyImage& image, OpticalTruth& truth) {
  OpticalLoad load;
  truth.phase = ScriptedLoad(t_s, load);
  Render(load, image, truth);
}

OpticalSim::OpticalSim(const Params& p)
    : model_(p), period_ns_(static_cast<std::int64_t>(std::llround(1e9 / p.rate_hz))) {}

void OpticalSim::Process() {
  const std::int64_t now = NowNs();
  if (start_ns_ < 0) start_ns_ = now;
  model_.Render(static_cast<double>(now - start_ns_) * 1e-9, image_, truth_);
  images.Emit(image_, now);
  truth.Emit(truth_, now);
}

}  // namespace vtp
