#pragma once
/// @file
/// The sweep's processing chain (internal to tests/testing/tactile_sweep*.cpp): the chain of
/// tests/stages/tactile/tactile_accuracy_test.cpp, its options the same, driven by
/// TactileSimModel::RenderContacts so a case places its contact itself.

#include <cmath>
#include <numbers>
#include <span>
#include <stdexcept>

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
