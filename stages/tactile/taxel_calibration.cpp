#include "stages/tactile/taxel_calibration.h"

#include <cmath>
#include <stdexcept>

#include "pipeline/config_error.h"
#include "stages/tactile/calibration_fit.h"

namespace vtp {

TaxelCalibratorOptions TaxelCalibrationParams::Options() const {
  TaxelCalibratorOptions o;
  o.tare_frames = tare_frames;
  o.drift_tau_s = drift_tau_s;
  o.contact_threshold_sigma = contact_threshold_sigma;
  o.noise_floor_counts = noise_floor_counts;
  o.adc_min_counts = adc_min_counts;
  o.adc_max_counts = adc_max_counts;
  o.detect_stuck = detect_stuck;
  return o;
}

void TaxelCalibration::Start() {
  if (!p_.calibration.empty()) {
    file_ = ReadCalibrationFile(p_.calibration, "calibration");
    const CalibrationData& f = *file_;
    if (p_.rows != 0 && (p_.rows != f.rows || p_.cols != f.cols)) {
      throw ConfigError("rows", "rows × cols = " + std::to_string(p_.rows) + " × " +
                                    std::to_string(p_.cols) + " but " + p_.calibration +
                                    " calibrates " + std::to_string(f.rows) + " × " +
                                    std::to_string(f.cols));
    }
    if (f.taxels() > kMaxTaxels) {
      throw ConfigError("calibration", p_.calibration + ": " + std::to_string(f.taxels()) +
                                           " taxels exceed a frame's capacity (" +
                                           std::to_string(kMaxTaxels) + ")");
    }
    if (f.has_crosstalk() && p_.crosstalk_ratio != 0) {
      throw ConfigError("crosstalk_ratio", "crosstalk_ratio is set but " + p_.calibration +
                                               " has its own crosstalk: set one of them");
    }
    if (!f.pwl.empty() && !p_.pwl_file.empty()) {
      throw ConfigError("pwl_file", "pwl_file is set but " + p_.calibration +
                                        " has its own pwl curves: set one of them");
    }
  }
  if (!p_.pwl_file.empty()) shared_pwl_ = ReadTactileFiltersPwl(p_.pwl_file, "pwl_file");
  if (p_.saturation_pressure_pa > 0) {
    constexpr int kPoints = 161;  // as `vtpipe calibrate` writes it
    const double p_sat = p_.saturation_pressure_pa;
    shared_pwl_ = SaturationInverseCurve(p_sat, -0.05 * p_sat, 2 * p_sat, kPoints);
  }
  if (file_) {
    Build(file_->rows, file_->cols, file_->sensor_id);
  } else if (p_.rows != 0) {
    Build(p_.rows, p_.cols, 0);
  }
}

void TaxelCalibration::Build(int rows, int cols, std::uint32_t sensor_id) {
  CalibrationData data = file_ ? *file_ : IdentityCalibration(rows, cols, sensor_id);
  if (!file_) {
    data.gain_pa_per_count.assign(static_cast<std::size_t>(rows * cols), p_.gain_pa_per_count);
    data.crosstalk_ratio = p_.crosstalk_ratio;
  }
  if (shared_pwl_) data.pwl = {*shared_pwl_};
  try {
    calibrator_ = std::make_unique<TaxelCalibrator>(data, p_.Options());
  } catch (const std::invalid_argument& e) {
    if (file_) throw ConfigError("calibration", p_.calibration + ": " + e.what());
    throw ConfigError("crosstalk_ratio", e.what());
  }
  sensor_id_ = data.sensor_id;
  sensor_known_ = file_.has_value();
}

bool TaxelCalibration::Accept(const TactileFrame& f) {
  if (f.unit != TactileUnit::kRawCounts || f.rows < 1 || f.cols < 1 || f.size() > kMaxTaxels) {
    return false;
  }
  // Without a file or dimensions the first frame decides (allocating once, while warming).
  // A frame from another sensor would be calibrated with the wrong baselines: refuse it.
  if (!calibrator_) Build(f.rows, f.cols, f.sensor_id);
  if (f.rows != calibrator_->rows() || f.cols != calibrator_->cols()) return false;
  if (!sensor_known_) {
    sensor_id_ = f.sensor_id;
    sensor_known_ = true;
  }
  return f.sensor_id == sensor_id_;
}

void TaxelCalibration::Process() {
  // The raw frame is read where it lies and the calibrated one is written in place.
  while (const Message<TactileFrame>* in = raw.ReadInPlace()) {
    const TactileFrame& f = in->payload;
    if (!Accept(f)) {
      CountBadInput();
      continue;
    }
    const double dt_s =
        last_origin_ns_ < 0 ? 0.0 : static_cast<double>(in->origin_ns - last_origin_ns_) * 1e-9;
    last_origin_ns_ = in->origin_ns;
    const auto n = static_cast<std::size_t>(f.size());
    TactileFrame& out = frames.Prepare();
    const CalibrationStatus status = calibrator_->Calibrate(
        std::span<const float>(f.values.data(), n), dt_s, std::span<float>(out.values.data(), n));
    const CalibrationReport& report = calibrator_->last_report();
    if (report.non_finite > 0) CountBadInput();
    non_finite_.Add(static_cast<std::uint64_t>(report.non_finite));
    saturated_.Add(static_cast<std::uint64_t>(report.saturated));
    filled_.Add(static_cast<std::uint64_t>(report.filled));
    dead_.RaiseTo(static_cast<std::uint64_t>(report.dead));
    if (status != CalibrationStatus::kCalibrated) return;  // taring: no output yet
    out.sensor_id = f.sensor_id;
    out.rows = f.rows;
    out.cols = f.cols;
    out.pitch_m = f.pitch_m;
    out.unit = TactileUnit::kPressurePa;
    out.layout = f.layout;
    out.radius_m = f.radius_m;
    calibrated_.Add();
    frames.EmitPrepared(in->origin_ns);
    return;  // one message per Process: the executor batches
  }
}

}  // namespace vtp
