#include "stages/plant/plant_optical.h"

#include <algorithm>
#include <cmath>

#include "pipeline/check.h"
#include "pipeline/params.h"
#include "stages/plant/plant_model.h"
#include "stages/sim/tactile_contact_model.h"

namespace vtp {

PlantOptical::PlantOptical(const Params& p) : p_(p) { ValidateParams(p_); }

void PlantOptical::Start() {
  model_.emplace(p_.optical);
  steps_ = 0;
  had_contact_ = false;
  dragged_m_.setZero();
}

void PlantOptical::LoadFor(const PlantContactTruth& c, const Eigen::Vector2d& shear_n,
                           OpticalLoad& load) const {
  VTP_CHECK(model_.has_value());
  const OpticalLayout& layout = model_->layout();
  for (auto& e : load.elements) e = OpticalLoad::Element{};
  if (!c.in_contact || !(c.normal_force_n > 0)) return;
  const OpticalSensorParams& s = p_.optical.sensor;
  const Eigen::Vector2d pad_centre(
      0.5 * static_cast<double>(p_.cols - 1) * p_.pitch_m + p_.offset_x_m,
      0.5 * static_cast<double>(p_.rows - 1) * p_.pitch_m + p_.offset_y_m);
  const double half_length_m = std::max(0.5 * c.line_length_m, 1e-6);
  const double half_width_m =
      std::max(p_.line_half_width_m * std::sqrt(c.normal_force_n / p_.reference_force_n),
               p_.min_half_width_m);
  // The weights are the line contact's pressure; its peak cancels in the normalisation.
  const PressurePatch patch =
      MakeLinePatch(c.normal_force_n, half_width_m, 2 * half_length_m, c.orientation_rad);
  double sum = 0;
  for (int i = 0; i < layout.count(); ++i) {
    const Eigen::Vector2d offset_px =
        layout.centre_px(i) - Eigen::Vector2d(s.centre_x_px, s.centre_y_px);
    const Eigen::Vector2d d =
        pad_centre + s.pixel_size_m * offset_px - Eigen::Vector2d(c.x_m, c.y_m);
    const double w = patch.PressurePa(d.x(), d.y());
    load.elements[static_cast<std::size_t>(i)].normal_n = w;
    sum += w;
  }
  if (!(sum > 0)) {
    for (auto& e : load.elements) e.normal_n = 0;
    return;
  }
  for (int i = 0; i < layout.count(); ++i) {
    OpticalLoad::Element& e = load.elements[static_cast<std::size_t>(i)];
    const double share = e.normal_n / sum;
    e.normal_n = share * c.normal_force_n;
    e.shear_x_n = share * shear_n.x();
    e.shear_y_n = share * shear_n.y();
    if (share > 0) {
      e.slip_x_m = dragged_m_.x();
      e.slip_y_m = dragged_m_.y();
      e.slipping = c.slipping;
    }
  }
}

void PlantOptical::Track(const PlantTruth& t) {
  const PlantContactTruth& c = t.contacts[static_cast<std::size_t>(p_.finger)];
  const Eigen::Vector2d xy(c.x_m, c.y_m);
  if (c.in_contact && had_contact_ && c.slipping) {
    dragged_m_ += xy - last_xy_m_;
    const double travel = dragged_m_.norm();
    if (travel > p_.feeler_travel_m) {  // the tip lets go and sticks again
      dragged_m_ *= std::fmod(travel, p_.feeler_travel_m) / travel;
    }
  } else if (!c.slipping) {
    dragged_m_.setZero();
  }
  had_contact_ = c.in_contact;
  last_xy_m_ = xy;
}

void PlantOptical::Process() {
  VTP_CHECK(model_.has_value());  // Start ran
  while (truth_in.Read(in_)) {
    const PlantTruth& t = in_.payload;
    Track(t);
    if (steps_++ % p_.every != 0) continue;
    // The object's load on the pad: minus the finger's friction on it, in the pad's x, y.
    const int finger = static_cast<int>(p_.finger);
    const PlantContactTruth& c = t.contacts[static_cast<std::size_t>(finger)];
    const Eigen::Vector3d friction_W = c.force_W - c.force_W.dot(c.normal_W) * c.normal_W;
    const Eigen::Matrix3d R_WS = t.X_WT.rotation.toRotationMatrix() * PlantModel::R_TS(finger);
    const Eigen::Vector2d shear(-friction_W.dot(R_WS.col(0)), -friction_W.dot(R_WS.col(1)));
    LoadFor(c, shear, load_);
    model_->Render(load_, image_, truth_);
    images.Emit(image_, in_.origin_ns);
    optical_truth.Emit(truth_, in_.origin_ns);
  }
}

}  // namespace vtp
