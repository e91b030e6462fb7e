#include "stages/tactile/optical_three_axis.h"

#include <algorithm>
#include <cmath>

#include "pipeline/params.h"

namespace vtp {

namespace {

bool SensorIsValid(const OpticalSensorParams& sensor) { return ParamFaults(sensor).empty(); }

}  // namespace

bool OpticalThreeAxisParams::RoisApart(double r) const {
  if (!(r >= 1) || !SensorIsValid(sensor)) return true;
  return OpticalLayout(sensor).MinDistancePx() >= 2 * r;
}

bool OpticalThreeAxisParams::RoisInsideImage(double r) const {
  if (!(r >= 1) || !SensorIsValid(sensor)) return true;
  const OpticalLayout layout(sensor);
  for (int i = 0; i < layout.count(); ++i) {
    const Eigen::Vector2d& c = layout.centre_px(i);
    if (!(c.x() - r >= -0.5 && c.y() - r >= -0.5 && c.x() + r <= sensor.image_width_px - 0.5 &&
          c.y() + r <= sensor.image_height_px - 0.5)) {
      return false;
    }
  }
  return true;
}

OpticalThreeAxisEstimator::OpticalThreeAxisEstimator(const OpticalThreeAxisParams& p)
    : p_(p),
      layout_(p.sensor),
      material_(
          OpticalMaterialFunction::Parse(p.sensor.material_breakpoints, "material_breakpoints")),
      reference_at_touch_(p.shear_reference != "layout"),
      pixel_area_m2_(p.sensor.pixel_size_m * p.sensor.pixel_size_m),
      threshold_fixed_(
          static_cast<std::int32_t>(std::floor(p.grey_threshold * (1 << kBaselineShift)))) {
  const int width = p.sensor.image_width_px;
  const int height = p.sensor.image_height_px;
  const double r = p.roi_radius_px;
  std::int32_t pixels = 0;
  for (int i = 0; i < layout_.count(); ++i) {
    row_begin_[static_cast<std::size_t>(i)] = static_cast<std::int32_t>(rows_.size());
    const Eigen::Vector2d& c = layout_.centre_px(i);
    const Eigen::Vector2i origin(static_cast<int>(std::lround(c.x())),
                                 static_cast<int>(std::lround(c.y())));
    origin_px_[static_cast<std::size_t>(i)] = origin;
    const int y0 = std::max(0, static_cast<int>(std::floor(c.y() - r)));
    const int y1 = std::min(height - 1, static_cast<int>(std::ceil(c.y() + r)));
    for (int y = y0; y <= y1; ++y) {
      const double dy = y - c.y();
      if (dy * dy > r * r) continue;
      const double half = std::sqrt(r * r - dy * dy);
      const int x0 = std::max(0, static_cast<int>(std::ceil(c.x() - half)));
      const int x1 = std::min(width - 1, static_cast<int>(std::floor(c.x() + half)));
      if (x1 < x0) continue;
      rows_.push_back({y * width + x0, pixels, x1 - x0 + 1, x0 - origin.x(), y - origin.y()});
      pixels += x1 - x0 + 1;
    }
  }
  row_begin_[static_cast<std::size_t>(layout_.count())] = static_cast<std::int32_t>(rows_.size());
  baseline_sum_.assign(static_cast<std::size_t>(pixels), 0);
  baseline_.assign(static_cast<std::size_t>(pixels), 0);
}

void OpticalThreeAxisEstimator::ResetBaseline() {
  baseline_seen_ = 0;
  std::fill(baseline_sum_.begin(), baseline_sum_.end(), 0);
  state_ = {};
  has_previous_t_ = false;
  touching_ = false;
  stiffness_ = StiffnessClass::kUnknown;
}

void OpticalThreeAxisEstimator::AccumulateBaseline(const GreyImage& image) {
  for (const RoiRow& row : rows_) {
    const std::uint8_t* pixels = &image.pixels[static_cast<std::size_t>(row.pixel_begin)];
    std::int32_t* sum = &baseline_sum_[static_cast<std::size_t>(row.baseline_begin)];
    for (std::int32_t k = 0; k < row.length; ++k) sum[k] += pixels[k];
  }
  if (++baseline_seen_ == p_.baseline_frames) {
    const double scale = static_cast<double>(1 << kBaselineShift) / p_.baseline_frames;
    for (std::size_t k = 0; k < baseline_.size(); ++k) {
      baseline_[k] = static_cast<std::int16_t>(std::lround(baseline_sum_[k] * scale));
    }
  }
}

bool OpticalThreeAxisEstimator::Update(const GreyImage& image, std::int64_t t_ns,
                                       OpticalForces& out) {
  if (image.width != p_.sensor.image_width_px || image.height != p_.sensor.image_height_px) {
    return false;
  }
  out.sensor_id = static_cast<std::uint32_t>(p_.sensor_id);
  out.count = layout_.count();
  if (!baseline_ready()) {
    AccumulateBaseline(image);
    out.baseline_ready = false;
    out.flags = kFlagSearch;
    out.max_force_element = -1;
    out.repush_direction_S.setZero();
    out.total_normal_n = 0;
    out.stiffness = StiffnessClass::kUnknown;
    for (int i = 0; i < layout_.count(); ++i) {
      OpticalForces::Element& e = out.elements[static_cast<std::size_t>(i)];
      e = OpticalForces::Element{};
      e.centroid_x_px = layout_.centre_px(i).x();
      e.centroid_y_px = layout_.centre_px(i).y();
    }
    return true;
  }
  const double dt_s = has_previous_t_ ? static_cast<double>(t_ns - previous_t_ns_) * 1e-9 : 0.0;
  for (int i = 0; i < layout_.count(); ++i) {
    UpdateElement(i, image, dt_s, out.elements[static_cast<std::size_t>(i)]);
  }
  out.baseline_ready = true;
  UpdateArray(t_ns, out);
  previous_t_ns_ = t_ns;
  has_previous_t_ = true;
  return true;
}

void OpticalThreeAxisEstimator::UpdateElement(int i, const GreyImage& image, double dt_s,
                                              OpticalForces::Element& e) {
  // Δg in 1/16 grey levels; pixels at or below the threshold are not contact area and
  // weigh 0. Per row: Σw, Σw·k (k along the row) and the count; the moments follow.
  const std::int16_t threshold = static_cast<std::int16_t>(threshold_fixed_);
  std::int64_t sum = 0, sum_x = 0, sum_y = 0;
  std::int32_t n = 0;
  const std::size_t row_end = static_cast<std::size_t>(row_begin_[static_cast<std::size_t>(i) + 1]);
  for (std::size_t r = static_cast<std::size_t>(row_begin_[static_cast<std::size_t>(i)]);
       r < row_end; ++r) {
    const RoiRow& row = rows_[r];
    const std::uint8_t* pixels = &image.pixels[static_cast<std::size_t>(row.pixel_begin)];
    const std::int16_t* baseline = &baseline_[static_cast<std::size_t>(row.baseline_begin)];
    // 16-bit lanes (|Δg| ≤ 255·16, k < 2^15) let the compiler use 8-wide multiply-adds.
    std::int32_t row_sum = 0, row_moment = 0, row_n = 0;
    const std::int16_t length = static_cast<std::int16_t>(row.length);
    for (std::int16_t k = 0; k < length; ++k) {
      const std::int16_t delta = static_cast<std::int16_t>(
          (static_cast<std::int16_t>(pixels[k]) << kBaselineShift) - baseline[k]);
      const std::int16_t w = delta > threshold ? delta : std::int16_t{0};
      row_sum += w;
      row_moment += static_cast<std::int32_t>(w) * static_cast<std::int32_t>(k);
      row_n += delta > threshold ? 1 : 0;
    }
    sum += row_sum;
    sum_x += row_moment + static_cast<std::int64_t>(row.x_offset_px) * row_sum;
    sum_y += static_cast<std::int64_t>(row.y_offset_px) * row_sum;
    n += row_n;
  }
  const Eigen::Vector2d& nominal = layout_.centre_px(i);
  const Eigen::Vector2i& origin = origin_px_[static_cast<std::size_t>(i)];
  const Eigen::Vector2d centroid =
      sum > 0 ? Eigen::Vector2d(origin.x() + static_cast<double>(sum_x) / static_cast<double>(sum),
                                origin.y() + static_cast<double>(sum_y) / static_cast<double>(sum))
              : nominal;
  e.integrated_grey = static_cast<double>(sum) / (1 << kBaselineShift) * pixel_area_m2_;
  e.linear_force_n = p_.sensor.c_v * e.integrated_grey;
  e.contact_pixels = n;
  e.centroid_x_px = centroid.x();
  e.centroid_y_px = centroid.y();
  const double normal_n = sum > 0 ? material_.Eval(e.linear_force_n) : 0.0;

  ElementState& s = state_[static_cast<std::size_t>(i)];
  Eigen::Vector2d displacement_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_m_s = Eigen::Vector2d::Zero();
  bool slip = false;
  if (normal_n >= p_.contact_force_n) {
    if (!s.in_contact) {
      s.in_contact = true;
      s.has_previous = false;
      s.reference_px = reference_at_touch_ ? centroid : nominal;
    }
    displacement_px = centroid - s.reference_px;
    if (s.has_previous && dt_s > 0) {
      const Eigen::Vector2d step_m = (centroid - s.previous_px) * p_.sensor.pixel_size_m;
      velocity_m_s = step_m / dt_s;
      const double limit_m =
          p_.slip_sample_period_s > 0 ? p_.dr_m * dt_s / p_.slip_sample_period_s : p_.dr_m;
      slip = step_m.norm() > limit_m;
    }
    s.previous_px = centroid;
    s.has_previous = true;
  } else {
    s.in_contact = false;
    s.has_previous = false;
  }
  e.displacement_x_px = displacement_px.x();
  e.displacement_y_px = displacement_px.y();
  e.displacement_x_m = displacement_px.x() * p_.sensor.pixel_size_m;
  e.displacement_y_m = displacement_px.y() * p_.sensor.pixel_size_m;
  e.velocity_x_m_s = velocity_m_s.x();
  e.velocity_y_m_s = velocity_m_s.y();
  e.force_n = Eigen::Vector3d(p_.sensor.shear_stiffness_n_m * e.displacement_x_m,
                              p_.sensor.shear_stiffness_n_m * e.displacement_y_m, normal_n);
  e.flags = (normal_n >= p_.touch_force_n ? kFlagTouch : 0u) |
            (normal_n >= p_.over_force_n ? kFlagOver : 0u) | (slip ? kFlagSlip : 0u);
}

void OpticalThreeAxisEstimator::UpdateArray(std::int64_t t_ns, OpticalForces& out) {
  std::int32_t best = -1;
  double best_n = 0, total_n = 0;
  std::uint32_t any = 0;
  bool contact = false;
  for (int i = 0; i < layout_.count(); ++i) {
    const OpticalForces::Element& e = out.elements[static_cast<std::size_t>(i)];
    if (!state_[static_cast<std::size_t>(i)].in_contact) continue;
    contact = true;
    any |= e.flags;
    total_n += e.force_n.z();
    if (best < 0 || e.force_n.z() > best_n) {
      best = i;
      best_n = e.force_n.z();
    }
  }
  std::uint32_t flags = any & (kFlagTouch | kFlagSlip | kFlagOver);
  if (!contact) {
    flags |= kFlagSearch;
  } else if ((flags & kFlagTouch) == 0) {
    flags |= kFlagMove;
  }
  out.flags = flags;
  out.max_force_element = best;
  out.total_normal_n = total_n;
  if (best >= 0) {
    out.repush_direction_S = layout_.normal_S(best);
  } else {
    out.repush_direction_S.setZero();
  }

  // Stiffness class: how much the force grew within Δt of touching.
  if ((flags & kFlagTouch) == 0) {
    touching_ = false;
    stiffness_ = StiffnessClass::kUnknown;
  } else if (!touching_) {
    touching_ = true;
    touch_t_ns_ = t_ns;
    touch_force_n_ = best_n;
    stiffness_ = StiffnessClass::kUnknown;
  } else if (stiffness_ == StiffnessClass::kUnknown &&
             t_ns - touch_t_ns_ >= std::llround(p_.progress_time_s * 1e9)) {
    stiffness_ =
        best_n - touch_force_n_ < p_.soft_delta_n ? StiffnessClass::kSoft : StiffnessClass::kHard;
  }
  out.stiffness = stiffness_;
}

void OpticalThreeAxis::Process() {
  if (!images.Read(message_)) return;
  if (!estimator_.Update(message_.payload, message_.origin_ns, forces_)) {
    CountBadInput();
    return;
  }
  forces.Emit(forces_, message_.origin_ns);
}

}  // namespace vtp
