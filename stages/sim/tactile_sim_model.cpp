#include "stages/sim/tactile_sim_model.h"

#include <algorithm>
#include <cmath>

#include "pipeline/check.h"
#include "pipeline/params.h"
#include "stages/tactile/axis_angle.h"

namespace vtp {
namespace {

/// Validates first, so that every member below is built from good parameters.
TactileSimParams Effective(TactileSimParams p) {
  ValidateParams(p);
  p.ApplyNonidealPreset();
  if (p.ideal) {
    p.SwitchOffNonidealities();
  }
  return p;
}

double ResolveRadius(const TactileSimParams& p, TactileLayout layout) {
  if (layout != TactileLayout::kCylinder) return 0;
  return p.radius_m > 0 ? p.radius_m : p.cols * p.pitch_m / (2 * M_PI);
}

TactileLayout LayoutOf(const TactileSimParams& p) {
  TactileLayout layout = TactileLayout::kFlat;
  VTP_CHECK(ParseLayout(p.layout, layout));
  return layout;
}

}  // namespace

TactileSimModel::TactileSimModel(const TactileSimParams& p)
    : p_(Effective(p)),
      layout_(LayoutOf(p_)),
      radius_m_(ResolveRadius(p_, layout_)),
      geometry_{p_.rows, p_.cols, p_.pitch_m,
                layout_ == TactileLayout::kCylinder ? 2 * M_PI * radius_m_ : 0, p_.subsamples},
      motion_(p_, 0.5 * (p_.cols - 1) * p_.pitch_m + p_.start_x_m,
              0.5 * (p_.rows - 1) * p_.pitch_m + p_.start_y_m),
      calibration_(DrawCalibration(p_, geometry_.WrapsColumns())),
      // The noise stream starts from a hash of the seed, far from the calibration's.
      noise_(Random(static_cast<std::uint64_t>(p_.seed) + 0x632BE59BD9B4E019ULL).NextU64()) {
  VTP_CHECK(ParseIndenter(p_.indenter, shapes_[0]));
  for (std::size_t k = 0; k < p_.extra.size(); ++k) {
    VTP_CHECK(ParseIndenter(p_.extra[k].indenter, shapes_[k + 1]));
  }
}

PressurePatch TactileSimModel::PatchFor(IndenterShape shape, double force_n,
                                        double orientation_rad) const {
  // Contact size follows Hertz from its value at the peak force: a ∝ F^(1/3) for a
  // sphere, b ∝ F^(1/2) across a line; a flat punch keeps its radius.
  const double relative = p_.peak_force_n > 0 ? force_n / p_.peak_force_n : 1;
  switch (shape) {
    case IndenterShape::kSphere:
      return MakeSpherePatch(force_n, p_.contact_radius_m * std::cbrt(relative));
    case IndenterShape::kLine:
      return MakeLinePatch(force_n, p_.line_half_width_m * std::sqrt(relative), p_.line_length_m,
                           orientation_rad);
    case IndenterShape::kPunch:
      return MakePunchPatch(force_n, p_.punch_radius_m);
    case IndenterShape::kNone:
      break;
  }
  return {};
}

void TactileSimModel::Render(double t_s, TactileFrame& frame, ContactTruth& truth) {
  const int n = geometry_.rows * geometry_.cols;
  std::fill(force_n_.begin(), force_n_.begin() + n, 0.0);
  truth.count = 0;

  const MotionState primary = motion_.At(t_s);
  const double turned = primary.orientation_rad - p_.orientation_rad;
  const double cos_t = std::cos(turned), sin_t = std::sin(turned);
  for (std::size_t k = 0; k < shapes_.size(); ++k) {
    if (shapes_[k] == IndenterShape::kNone) continue;
    const double ratio = k == 0 ? 1.0 : p_.extra[k - 1].force_ratio;
    const double force_n = primary.force_n * ratio;
    if (!(force_n > 0)) continue;
    // Further contacts ride on the primary one as points of one rigid object.
    double ox = 0, oy = 0;
    if (k > 0) {
      ox = cos_t * p_.extra[k - 1].offset_x_m - sin_t * p_.extra[k - 1].offset_y_m;
      oy = sin_t * p_.extra[k - 1].offset_x_m + cos_t * p_.extra[k - 1].offset_y_m;
    }
    const double x = primary.x_m + ox, y = primary.y_m + oy;
    const PressurePatch patch = PatchFor(shapes_[k], force_n, primary.orientation_rad);
    AddTaxelForces(patch, x, y, geometry_, force_n_);

    const PatchMoments on = IntegrateOnSensor(patch, x, y, geometry_);
    if (!(on.force_n > 1e-12 * force_n)) continue;  // wholly off the sensor
    ContactTruth::Contact& c = truth.contacts[static_cast<std::size_t>(truth.count++)];
    c.x_m = x + on.first_moment_x_n_m / on.force_n;
    c.y_m = y + on.first_moment_y_n_m / on.force_n;
    if (geometry_.circumference_m > 0) {  // arc length in [−pitch/2, C − pitch/2)
      const double half = 0.5 * geometry_.pitch_m, turn = geometry_.circumference_m;
      c.x_m = c.x_m + half - turn * std::floor((c.x_m + half) / turn) - half;
    }
    c.force_n = on.force_n;
    c.orientation_rad = shapes_[k] == IndenterShape::kLine ? FoldAxis(primary.orientation_rad) : 0;
    c.area_m2 = on.area_m2;
    c.slipping = primary.slipping;
    c.id = static_cast<std::int32_t>(k);
    c.velocity_x_m_s = primary.velocity_x_m_s - primary.angular_velocity_rad_s * oy;
    c.velocity_y_m_s = primary.velocity_y_m_s + primary.angular_velocity_rad_s * ox;
    const double share = ratio * on.force_n / force_n;  // tangential load on the sensor
    c.shear_x_n = primary.shear_x_n * share;
    c.shear_y_n = primary.shear_y_n * share;
  }

  FinishFrame(t_s, frame);
}

void TactileSimModel::RenderContacts(double t_s, std::span<const IndenterContact> contacts,
                                     TactileFrame& frame, ContactTruth& truth) {
  const int n = geometry_.rows * geometry_.cols;
  std::fill(force_n_.begin(), force_n_.begin() + n, 0.0);
  truth.count = 0;
  const std::size_t used = std::min<std::size_t>(contacts.size(), ContactTruth::kMaxContacts);
  for (std::size_t k = 0; k < used; ++k) {
    const IndenterContact& in = contacts[k];
    if (in.shape == IndenterShape::kNone || !(in.force_n > 0)) continue;
    PressurePatch patch = PatchFor(in.shape, in.force_n, in.orientation_rad);
    if (in.shape == IndenterShape::kLine && in.line_length_m > 0) {
      patch = MakeLinePatch(in.force_n, patch.half_width_m, in.line_length_m, in.orientation_rad);
    }
    AddTaxelForces(patch, in.x_m, in.y_m, geometry_, force_n_);
    const PatchMoments on = IntegrateOnSensor(patch, in.x_m, in.y_m, geometry_);
    if (!(on.force_n > 1e-12 * in.force_n)) continue;  // wholly off the sensor
    ContactTruth::Contact& c = truth.contacts[static_cast<std::size_t>(truth.count++)];
    c.x_m = in.x_m + on.first_moment_x_n_m / on.force_n;
    c.y_m = in.y_m + on.first_moment_y_n_m / on.force_n;
    if (geometry_.circumference_m > 0) {  // arc length in [−pitch/2, C − pitch/2)
      const double half = 0.5 * geometry_.pitch_m, turn = geometry_.circumference_m;
      c.x_m = c.x_m + half - turn * std::floor((c.x_m + half) / turn) - half;
    }
    c.force_n = on.force_n;
    c.orientation_rad = in.shape == IndenterShape::kLine ? FoldAxis(in.orientation_rad) : 0;
    c.area_m2 = on.area_m2;
    c.slipping = in.slipping;
    c.id = static_cast<std::int32_t>(k);
    c.velocity_x_m_s = in.velocity_x_m_s;
    c.velocity_y_m_s = in.velocity_y_m_s;
    const double share = on.force_n / in.force_n;
    c.shear_x_n = in.shear_x_n * share;
    c.shear_y_n = in.shear_y_n * share;
  }
  FinishFrame(t_s, frame);
}

void TactileSimModel::RenderTaxelForces(double t_s, std::span<const double> taxel_force_n,
                                        TactileFrame& frame) {
  const auto n = static_cast<std::size_t>(geometry_.rows * geometry_.cols);
  VTP_CHECK(taxel_force_n.size() == n);
  std::copy(taxel_force_n.begin(), taxel_force_n.end(), force_n_.begin());
  FinishFrame(t_s, frame);
}

void TactileSimModel::FinishFrame(double t_s, TactileFrame& frame) {
  const int n = geometry_.rows * geometry_.cols;
  const double inv_area = 1 / (geometry_.pitch_m * geometry_.pitch_m);
  for (int i = 0; i < n; ++i) {
    pressure_pa_[static_cast<std::size_t>(i)] = force_n_[static_cast<std::size_t>(i)] * inv_area;
  }
  frame.sensor_id = static_cast<std::uint32_t>(p_.sensor_id);
  frame.rows = geometry_.rows;
  frame.cols = geometry_.cols;
  frame.pitch_m = geometry_.pitch_m;
  frame.unit = TactileUnit::kRawCounts;
  frame.layout = layout_;
  frame.radius_m = radius_m_;
  RenderRawCountsWithState(calibration_, std::span<double>(pressure_pa_.data(), n), t_s, noise_,
                           mismatch_state_, coupled_pa_, std::span<float>(frame.values.data(), n));
}

}  // namespace vtp
