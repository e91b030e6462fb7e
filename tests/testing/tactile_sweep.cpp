#include "tests/testing/tactile_sweep.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include <unistd.h>

#include "stages/sim/calibration_fit_sim.h"
#include "stages/sim/lab_calibration_session.h"
#include "stages/sim/tactile_sim_model.h"
#include "stages/tactile/calibration_fit.h"
#include "stages/tactile/calibration_fit_csv.h"
#include "stages/tactile/calibration_response_table.h"

namespace vtp::sweep {
namespace {

constexpr double kPitch = 0.005;
constexpr double kRateHz = 1900;

void SetMismatch(Condition& c, const std::string& name, const TactileMismatchParams& lab, bool on) {
  TactileMismatchParams& m = c.mismatch;
  if (name == "saturation_shape") m.saturation_shape = on ? lab.saturation_shape : "exponential";
  if (name == "hysteresis") {
    m.hysteresis_ratio = on ? lab.hysteresis_ratio : 0;
    m.hysteresis_tau_s = lab.hysteresis_tau_s;  // unused at ratio 0; an "only" line's the preset's
  }
  if (name == "drift_walk")
    m.drift_walk_counts_per_sqrt_s = on ? lab.drift_walk_counts_per_sqrt_s : 0;
  if (name == "drift_settle") m.drift_settle_counts = on ? lab.drift_settle_counts : 0;
  if (name == "area_spread") m.area_spread = on ? lab.area_spread : 0;
  if (name == "thermal") {
    m.thermal_offset_counts = on ? lab.thermal_offset_counts : 0;
    m.thermal_gain = on ? lab.thermal_gain : 0;
  }
  if (name == "far_coupling") m.coupling_far_ratio = on ? lab.coupling_far_ratio : 0;
  if (name == "scan_ghost") {
    m.scan_ghost_decay = on ? lab.scan_ghost_decay : 0;
    c.scan_ghost_ratio = on ? 0.02 : 0;
  }
}

/// The table calibration of `fit` (its offsets the tare's).
CalibrationData TableCalibration(const CalibrationRecording& rec, const CalibrationFit& fit,
                                 const CalibrationFitOptions& options) {
  return ToCalibrationDataWithTable(fit, FitResponseTable(rec, fit), options);
}

}  // namespace

std::vector<std::string> EffectNames() {
  return {"saturation_shape", "hysteresis", "drift_walk",   "drift_settle",
          "area_spread",      "thermal",    "far_coupling", "scan_ghost"};
}

std::vector<std::string> MemorylessEffectNames() {
  return {"saturation_shape", "area_spread", "far_coupling", "scan_ghost"};
}

std::vector<std::string> HistoryEffectNames() {
  return {"hysteresis", "drift_walk", "drift_settle", "thermal"};
}

std::vector<Condition> StandardConditions() {
  Condition lab{"mismatch", TactileMismatchParams::Lab(), 0.02, Calibration::kFitted};
  lab.mismatch.nonideal = "none";  // the values themselves, so a caller can change one
  Condition table = lab;
  table.name = "mismatch+table";
  table.calibration = Calibration::kFittedTable;
  return {
      {"oracle", {}, 0, Calibration::kOracle}, {"fitted", {}, 0, Calibration::kFitted}, lab, table};
}

namespace {

/// The lab preset's mismatched sensor ("mismatch") under another name and calibration.
Condition Mismatch(const std::string& name, Calibration calibration) {
  Condition c = StandardConditions()[2];
  c.name = name;
  c.calibration = calibration;
  return c;
}

}  // namespace

std::vector<Condition> KernelConditions() {
  return {Mismatch("mismatch+kernel", Calibration::kFittedKernel),
          Mismatch("mismatch+table+kernel", Calibration::kFittedTableKernel)};
}

std::vector<Condition> MonotoneConditions() {
  return {Mismatch("mismatch+monotone", Calibration::kFittedMonotone),
          Mismatch("mismatch+monotone+kernel", Calibration::kFittedMonotoneKernel)};
}

Condition LabWithOnly(const std::string& keep, Calibration calibration) {
  Condition c{"only " + keep, {}, 0, calibration};
  SetMismatch(c, keep, TactileMismatchParams::Lab(), true);
  return c;
}

Condition LabWithout(const std::string& drop, Calibration calibration) {
  return LabWithoutThese({drop}, calibration);
}

Condition LabWithoutThese(const std::vector<std::string>& drop, Calibration calibration) {
  const std::vector<std::string> names = EffectNames();
  Condition c = StandardConditions()[2];
  c.name = "without";
  c.calibration = calibration;
  for (const std::string& d : drop) {
    if (std::find(names.begin(), names.end(), d) == names.end()) {
      throw std::invalid_argument("no effect named " + d);
    }
    c.name += (c.name == "without" ? " " : "+") + d;
    SetMismatch(c, d, TactileMismatchParams::Lab(), false);
  }
  return c;
}

WorkDirectory::WorkDirectory(const std::string& name)
    : path_((std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid())))
                .string()) {
  std::filesystem::create_directories(path_);
}

WorkDirectory::~WorkDirectory() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

TactileSimParams SensorParams(const Condition& c, std::int64_t seed) {
  TactileSimParams p;  // the default non-idealities
  p.rows = 16;
  p.cols = 16;
  p.pitch_m = kPitch;
  p.rate_hz = kRateHz;
  p.seed = seed;
  p.mismatch = c.mismatch;
  p.scan_ghost_ratio = c.scan_ghost_ratio;
  return p;
}

CalibrationData Calibrate(const Condition& c, std::int64_t seed, const std::string& work_dir,
                          bool verbose) {
  const TactileSimParams p = SensorParams(c, seed);
  TactileSimModel model(p);
  if (c.calibration == Calibration::kOracle) {
    CalibrationFit fit = TrueCalibrationFit(model.TrueCalibration());
    fit.max_coupled_pressure_pa = 50e3;
    return ToCalibrationData(fit);
  }
  const CalibrationRecording session = RecordLabCalibration(model);
  const std::string stem = work_dir + "/sensor" + std::to_string(seed) + "_" +
                           (c.mismatch.AllOff() && c.scan_ghost_ratio == 0 ? "ideal" : "mismatch");
  WriteCalibrationCsv(stem + "_session.csv", stem + "_pressure.csv", session);
  CalibrationRecording read =
      ReadCalibrationCsv(stem + "_session.csv", stem + "_pressure.csv", p.rows, p.cols);
  read.sensor_id = session.sensor_id;
  read.inverted = session.inverted;
  read.wraps_columns = session.wraps_columns;
  const bool kernel = c.calibration == Calibration::kFittedKernel ||
                      c.calibration == Calibration::kFittedTableKernel ||
                      c.calibration == Calibration::kFittedMonotoneKernel;
  const bool monotone = c.calibration == Calibration::kFittedMonotone ||
                        c.calibration == Calibration::kFittedMonotoneKernel;
  const bool table = c.calibration == Calibration::kFittedTable ||
                     c.calibration == Calibration::kFittedTableKernel;
  CalibrationFitOptions options;  // `vtpipe calibrate`'s defaults (+ --crosstalk-kernel 3)
  if (kernel) options.coupling_kernel_radius_pitches = kKernelRadiusPitches;
  if (monotone) options.response_shape = ResponseShape::kMonotone;  // --response-shape monotone
  const CalibrationFit fitted = FitCalibration(read, options);
  // The table is measured from the offsets the pipeline's tare sees.
  const CalibrationFit fit = table ? TareOffsets(read, fitted) : fitted;
  if (verbose) {
    std::printf(
        "  sensor %lld %s: fit rms %.2f counts, ratio %.4f (true %.4f), p_sat %.0f Pa, "
        "%zu dead, %s\n",
        static_cast<long long>(seed), c.name.c_str(), fit.rms_counts_all, fit.coupling_ratio,
        p.coupling_ratio, fit.saturation_pressure_pa, fit.dead.size(),
        fit.converged ? "converged" : "NOT converged");
  }
  const CalibrationData data =
      table ? TableCalibration(read, fit, options) : ToCalibrationData(fit, options);
  const std::string file = stem + (table ? "_table" : "") + (monotone ? "_monotone" : "") +
                           (kernel ? "_kernel" : "") + "_calibration.yaml";
  WriteCalibrationFile(file, data);
  return ReadCalibrationFile(file);
}

double Samples::LatencyMs(int tag) const {
  for (std::size_t i = 0; i < slip_tag.size(); ++i) {
    if (slip_tag[i] == tag) return slip_latency_ms[i];
  }
  return std::nan("");
}

void Samples::Append(const Samples& o) {
  auto cat = [](std::vector<double>& a, const std::vector<double>& b) {
    a.insert(a.end(), b.begin(), b.end());
  };
  cat(centroid_pitch, o.centroid_pitch);
  cat(force_percent, o.force_percent);
  cat(orientation_deg, o.orientation_deg);
  cat(latency_ms, o.latency_ms);
  cat(slip_latency_ms, o.slip_latency_ms);
  static_tag.insert(static_tag.end(), o.static_tag.begin(), o.static_tag.end());
  orientation_tag.insert(orientation_tag.end(), o.orientation_tag.begin(), o.orientation_tag.end());
  slip_tag.insert(slip_tag.end(), o.slip_tag.begin(), o.slip_tag.end());
  slip_false.insert(slip_false.end(), o.slip_false.begin(), o.slip_false.end());
  slip_follow.insert(slip_follow.end(), o.slip_follow.begin(), o.slip_follow.end());
  cat(latency_slow_ms, o.latency_slow_ms);
  frames += o.frames;
  missed += o.missed;
  cases += o.cases;
  out_of_range += o.out_of_range;
  true_slips += o.true_slips;
  recalled += o.recalled;
  slow_true_slips += o.slow_true_slips;
  slow_recalled += o.slow_recalled;
  reported += o.reported;
  correct += o.correct;
  hold_false_slips += o.hold_false_slips;
  hold_peak_measure = std::max(hold_peak_measure, o.hold_peak_measure);
  cat(hold_peak_each, o.hold_peak_each);
  hold_false_each.insert(hold_false_each.end(), o.hold_false_each.begin(), o.hold_false_each.end());
  cat(hold_false_at_s, o.hold_false_at_s);
  hold_s += o.hold_s;
}

const SlipFollow& Samples::Follow(int tag) const {
  for (std::size_t i = 0; i < slip_tag.size() && i < slip_follow.size(); ++i) {
    if (slip_tag[i] == tag) return slip_follow[i];
  }
  throw std::out_of_range("no slip trial with tag " + std::to_string(tag));
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace vtp::sweep
