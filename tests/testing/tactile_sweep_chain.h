#pragma once
/// @file
/// The sweep's processing chain (internal to tests/testing/tactile_sweep*.cpp): the chain of
/// tests/stages/tactile/tactile_accuracy_test.cpp, its options the same, driven by
/// TactileSimModel::RenderContacts so a case places its contact itself.

#include <cmath>
#include <numbers>
#include <span>
#include <stdexcept>

#include "stages/sim/random.h"
#include "stages/sim/tactile_sim_model.h"
#include "stages/tactile/calibration_core.h"
#include "stages/tactile/calibration_file.h"
#include "stages/tactile/contact_features.h"

namespace vtp::sweep {

inline constexpr double kPitch = 0.005;
inline constexpr double kRateHz = 1900;
inline constexpr int kPrimeFrames = 100 + 150;  // tare, then the noise estimate
inline constexpr double kDeg = std::numbers::pi / 180;

class Chain {
 public:
  Chain(const TactileSimParams& p, const CalibrationData& cal, bool fit_orientation,
        bool centroid_above_break = false, bool centroid_above_make = false)
      : Chain(p, cal, Features(fit_orientation, centroid_above_break, centroid_above_make)) {}
  /// ContactFeatures with `features` (Features() gives the sweep's).
  Chain(const TactileSimParams& p, const CalibrationData& cal,
        const ContactFeaturesParams& features)
      : model_(p), calibrator_(cal, CalibratorOptions()), features_(features, kMaxTaxels) {}

  static TaxelCalibratorOptions CalibratorOptions() {
    TaxelCalibratorOptions o;
    o.tare_frames = 100;
    o.drift_tau_s = 5;
    return o;
  }
  static ContactFeaturesParams Features(bool fit_orientation, bool centroid_above_break = false,
                                        bool centroid_above_make = false) {
    ContactFeaturesParams f;
    f.centroid_above_break = centroid_above_break;
    f.centroid_above_make = centroid_above_make;
    f.threshold_pa = 50;
    f.noise_frames = 100;
    f.noise_k = 6;
    f.fit_orientation = fit_orientation;
    return f;
  }

  /// Renders `contacts` at t_s and processes it; false while taring.
  bool Step(double t_s, std::span<const IndenterContact> contacts, ContactSet& set) {
    model_.RenderContacts(t_s, contacts, raw_, truth_);
    pressure_ = raw_;
    pressure_.unit = TactileUnit::kPressurePa;
    const auto n = static_cast<std::size_t>(raw_.size());
    const CalibrationStatus s =
        calibrator_.Calibrate(std::span<const float>(raw_.values.data(), n), 1 / kRateHz,
                              std::span<float>(pressure_.values.data(), n));
    if (s != CalibrationStatus::kCalibrated) return false;
    ContactEventBuffer events;
    if (features_.Update(TaxelGrid::Of(pressure_), 0, set, events) !=
        ContactFeatureExtractor::Result::kOk) {
      throw std::runtime_error("ContactFeatures failed");
    }
    return true;
  }
  /// Unloaded frames ending 1/rate before `t0_s`.
  void Prime(double t0_s) {
    ContactSet set;
    for (int k = kPrimeFrames; k >= 1; --k) Step(t0_s - k / kRateHz, {}, set);
  }
  /// The sweep's step load: primed up to `t0_s`, `contact` pressed from t0_s, 10 settling
  /// frames (the features' window) and `measured` more; `on_frame(set, truth)` for each
  /// measured frame with exactly one true contact.
  template <class OnFrame>
  void StepLoad(double t0_s, const IndenterContact& contact, int measured, OnFrame on_frame) {
    Prime(t0_s);
    for (int k = 0; k < 10 + measured; ++k) {
      ContactSet set;
      Step(t0_s + k / kRateHz, std::span<const IndenterContact>(&contact, 1), set);
      if (k < 10 || truth_.count != 1) continue;
      on_frame(set, truth_.contacts[0]);
    }
  }
  const ContactTruth& truth() const { return truth_; }
  /// The calibrated frame of the last Step (Pa).
  const TactileFrame& pressure() const { return pressure_; }
  TactileSimModel& model() { return model_; }
  const ContactFeatureExtractor& features() const { return features_; }

 private:
  TactileSimModel model_;
  TaxelCalibrator calibrator_;
  ContactFeatureExtractor features_;
  TactileFrame raw_, pressure_;
  ContactTruth truth_;
};

/// `sensor` holding a contact `size_m` across at `force_n`: the sphere's contact diameter,
/// the line's width (30 mm long: 6 taxels), the punch's diameter.
inline TactileSimParams SizedFor(TactileSimParams sensor, double size_m, double force_n) {
  sensor.peak_force_n = force_n;  // sizes hold at the case's force
  sensor.contact_radius_m = sensor.line_half_width_m = sensor.punch_radius_m = 0.5 * size_m;
  sensor.line_length_m = 0.03;
  return sensor;
}

/// A `shape` pressed with `force_n` within ±20 mm of the array's middle, at a random angle
/// (drawn from `r` in that order: x, y, angle).
inline IndenterContact InteriorContact(IndenterShape shape, double force_n, Random& r) {
  const double middle = 0.5 * 15 * kPitch;
  IndenterContact c;
  c.shape = shape;
  c.force_n = force_n;
  c.x_m = middle + (r.Uniform() - 0.5) * 0.04;
  c.y_m = middle + (r.Uniform() - 0.5) * 0.04;
  c.orientation_rad = (r.Uniform() - 0.5) * std::numbers::pi;
  return c;
}

inline const ContactSet::Contact* Nearest(const ContactSet& set, double x_m, double y_m) {
  const ContactSet::Contact* best = nullptr;
  double best_d = 1e9;
  for (int k = 0; k < set.count; ++k) {
    const auto& c = set.contacts[static_cast<std::size_t>(k)];
    const double d = std::hypot(c.x_m - x_m, c.y_m - y_m);
    if (d < best_d) best_d = d, best = &c;
  }
  return best;
}

}  // namespace vtp::sweep
