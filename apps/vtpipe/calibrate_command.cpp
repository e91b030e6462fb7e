// `vtpipe calibrate`: fits a taxel calibration from a recording of known loads (see
// stages/tactile/calibration_fit.h for the model and method, calibration_fit_csv.h for the
// CSV layout) and writes the calibration file.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "apps/vtpipe/commands.h"
#include "apps/vtpipe/json_output.h"
#include "pipeline/config_error.h"
#include "pipeline/param_visitors.h"
#include "stages/sim/calibration_fit_sim.h"
#include "stages/sim/lab_calibration_session.h"
#include "stages/sim/tactile_sim_model.h"
#include "stages/tactile/calibration_file.h"
#include "stages/tactile/calibration_fit.h"
#include "stages/tactile/calibration_fit_csv.h"
#include "stages/tactile/calibration_response_table.h"

namespace vtp::cli {

namespace {

/// TactileSim parameters from `--set name=value`; false (problems printed) when bad.
bool SimParams(const std::vector<std::string>& overrides, TactileSimParams& params) {
  YAML::Node node(YAML::NodeType::Map);
  for (const std::string& o : overrides) {
    const std::size_t eq = o.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::cerr << "vtpipe calibrate: --set " << o << ": expected param=value\n";
      return false;
    }
    node[o.substr(0, eq)] = o.substr(eq + 1);
  }
  std::vector<ParamProblem> problems;
  YamlParamReader reader(node, problems);
  params.Visit(reader);
  reader.ReportUnknownKeys();
  for (const ParamProblem& p : problems)
    std::cerr << "vtpipe calibrate: --set: " << p.message << "\n";
  return problems.empty();
}

std::string Num(double v, const char* format = "%.6g") {
  if (!std::isfinite(v)) return "null";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

void PrintText(const CalibrationFit& fit, const CalibrationFit* truth) {
  std::printf("sensor %u: %d x %d taxels, %zu dead, %d iterations%s\n", fit.sensor_id, fit.rows,
              fit.cols, fit.dead.size(), fit.iterations, fit.converged ? "" : " (not converged)");
  std::printf(
      "coupling ratio %.5f, scan ghost %.5f, p_sat %s, residual rms %.3f counts, max "
      "%.2f counts\n",
      fit.coupling_ratio, fit.scan_ghost_ratio,
      fit.saturation_pressure_pa > 0 ? Num(fit.saturation_pressure_pa, "%.0f Pa").c_str()
      : fit.response_curve.empty()   ? "linear"
                                     : "- (monotone curve)",
      fit.rms_counts_all, fit.max_abs_residual_counts);
  if (!fit.response_curve.empty()) {
    const MonotoneResponseCurve& curve = fit.response_curve;
    std::printf("monotone response, %d segments to %.0f Pa; R(q)/q at the knots:", curve.segments(),
                curve.range());
    for (int k = 1; k <= curve.segments(); ++k) {
      const double q = curve.knot_spacing() * k;
      std::printf(" %.4f", curve.Value(q) / q);
    }
    std::printf("\n");
  }
  if (!fit.coupling_kernel.empty()) {
    std::printf("coupling kernel (row offset, then column offsets -%d .. %d):\n",
                fit.coupling_kernel.back().drow, fit.coupling_kernel.back().drow);
    const int reach = fit.coupling_kernel.back().drow;
    for (int dr = -reach; dr <= reach; ++dr) {
      std::printf("%+3d:", dr);
      for (int dc = -reach; dc <= reach; ++dc) {
        const auto at =
            std::find_if(fit.coupling_kernel.begin(), fit.coupling_kernel.end(),
                         [&](const CouplingKernelTap& t) { return t.drow == dr && t.dcol == dc; });
        if (at == fit.coupling_kernel.end()) {
          std::printf("%9s", dr == 0 && dc == 0 ? "1" : ".");
        } else {
          std::printf("%9.5f", at->value);
        }
      }
      std::printf("\n");
    }
  }
  double gain_min = INFINITY, gain_max = 0, gain_sum = 0;
  int live = 0;
  for (double g : fit.gain_counts_per_pa) {
    if (!(g > 0)) continue;
    gain_min = std::min(gain_min, g);
    gain_max = std::max(gain_max, g);
    gain_sum += g;
    ++live;
  }
  if (live > 0) {
    std::printf("gain %.5g .. %.5g counts/Pa (mean %.5g)\n", gain_min, gain_max, gain_sum / live);
  }
  std::printf("residual rms per taxel (counts; row 0 first, '-' dead):\n");
  for (int r = 0; r < fit.rows; ++r) {
    for (int c = 0; c < fit.cols; ++c) {
      const auto i = static_cast<std::size_t>(r * fit.cols + c);
      if (fit.readings[i] == 0) {
        std::printf("%6s", "-");
      } else {
        std::printf("%6.2f", fit.rms_counts[i]);
      }
    }
    std::printf("\n");
  }
  if (truth == nullptr) return;
  double gain_err = 0, offset_err = 0;
  for (int i = 0; i < fit.taxels(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!(fit.gain_counts_per_pa[k] > 0) || !(truth->gain_counts_per_pa[k] > 0)) continue;
    gain_err =
        std::max(gain_err, std::abs(fit.gain_counts_per_pa[k] / truth->gain_counts_per_pa[k] - 1));
    offset_err = std::max(offset_err, std::abs(fit.offset_counts[k] - truth->offset_counts[k]));
  }
  std::printf(
      "against the simulator's truth: gain max error %.3f %%, offset max error %.3f "
      "counts, ratio %.5f (true %.5f), scan ghost %.5f (true %.5f), p_sat %s (true %s) Pa, "
      "dead %s\n",
      100 * gain_err, offset_err, fit.coupling_ratio, truth->coupling_ratio, fit.scan_ghost_ratio,
      truth->scan_ghost_ratio, Num(fit.saturation_pressure_pa, "%.0f").c_str(),
      Num(truth->saturation_pressure_pa, "%.0f").c_str(),
      fit.dead == truth->dead ? "as true" : "differ");
}

void PrintJson(const CalibrationFit& fit, const CalibrationFit* truth) {
  const auto g6 = [](double v) { return Rounded(v, "%.6g"); };
  const auto g9 = [](double v) { return Rounded(v, "%.9g"); };
  Json out = {{"sensor_id", fit.sensor_id},
              {"rows", fit.rows},
              {"cols", fit.cols},
              {"coupling_ratio", g9(fit.coupling_ratio)},
              {"scan_ghost_ratio", g9(fit.scan_ghost_ratio)},
              {"saturation_pressure_pa", g9(fit.saturation_pressure_pa)},
              {"rms_counts", g6(fit.rms_counts_all)},
              {"max_abs_residual_counts", g6(fit.max_abs_residual_counts)},
              {"iterations", fit.iterations},
              {"converged", fit.converged},
              {"dead", fit.dead}};
  if (!fit.coupling_kernel.empty()) {
    Json kernel = Json::array();
    for (const CouplingKernelTap& t : fit.coupling_kernel) {
      kernel.push_back(Json::array({t.drow, t.dcol, g9(t.value)}));
    }
    out["coupling_kernel"] = std::move(kernel);
  }
  if (!fit.response_curve.empty()) {
    Json slopes = Json::array();
    for (const double s : fit.response_curve.slopes()) slopes.push_back(g9(s));
    out["response_curve"] = {{"knot_spacing_pa", g9(fit.response_curve.knot_spacing())},
                             {"slopes", std::move(slopes)}};
  }
  Json taxels = Json::array();
  for (int i = 0; i < fit.taxels(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    Json taxel = {{"index", i},
                  {"row", i / fit.cols},
                  {"col", i % fit.cols},
                  {"gain_counts_per_pa", g9(fit.gain_counts_per_pa[k])},
                  {"offset_counts", g9(fit.offset_counts[k])},
                  {"drift_counts_per_s", g6(fit.drift_counts_per_s[k])},
                  {"rms_counts", g6(fit.rms_counts[k])},
                  {"readings", fit.readings[k]}};
    if (truth != nullptr) {
      taxel["true_gain_counts_per_pa"] = g9(truth->gain_counts_per_pa[k]);
      taxel["true_offset_counts"] = g9(truth->offset_counts[k]);
    }
    taxels.push_back(std::move(taxel));
  }
  out["taxels"] = std::move(taxels);
  if (truth != nullptr) {
    out["true_coupling_ratio"] = g9(truth->coupling_ratio);
    out["true_scan_ghost_ratio"] = g9(truth->scan_ghost_ratio);
    out["true_saturation_pressure_pa"] = g9(truth->saturation_pressure_pa);
  }
  PrintJsonLine(std::cout, out);
}

}  // namespace

int Calibrate(const CalibrateArgs& args) {
  if (args.sim == !args.csv.empty()) {
    std::cerr << "vtpipe calibrate: give exactly one of --sim and --csv\n";
    return kExitBadConfig;
  }
  CalibrationRecording recording;
  CalibrationFit truth;
  bool has_truth = false;
  try {
    if (args.sim) {
      TactileSimParams params;
      if (!SimParams(args.overrides, params)) return kExitBadConfig;
      TactileSimModel model(params);
      SimCalibrationSession session;
      session.uniform_levels = args.levels;
      session.uniform_max_pa = args.max_pa;
      session.frames_per_level = args.frames_per_level;
      session.press_frames = args.press_frames;
      recording =
          args.lab_session ? RecordLabCalibration(model) : RecordSimCalibration(model, session);
      truth = TrueCalibrationFit(model.TrueCalibration());
      has_truth = true;
      if (!args.write_csv.empty()) {
        WriteCalibrationCsv(args.write_csv, args.write_pressure, recording);
      }
    } else {
      if (args.rows <= 0 || args.cols <= 0) {
        std::cerr << "vtpipe calibrate: --csv needs --rows and --cols\n";
        return kExitBadConfig;
      }
      recording = ReadCalibrationCsv(args.csv, args.pressure_csv, args.rows, args.cols);
      recording.sensor_id = static_cast<std::uint32_t>(args.sensor_id);
      recording.wraps_columns = args.wrap_columns;
      recording.inverted = args.inverted;
    }
  } catch (const ConfigError& e) {
    std::cerr << "vtpipe calibrate: " << e.what() << "\n";
    return kExitBadConfig;
  }

  if (args.no_saturation && args.response_shape == "monotone") {
    std::cerr << "vtpipe calibrate: --no-saturation and --response-shape monotone contradict "
                 "each other (a linear response or a fitted curve)\n";
    return kExitBadConfig;
  }
  CalibrationFitOptions options;
  options.fit_coupling = !args.no_coupling;
  options.fit_saturation = !args.no_saturation;
  options.fit_drift = !args.no_drift;
  options.fit_scan_ghost = args.scan_ghost;
  options.coupling_kernel_radius_pitches = args.crosstalk_kernel_pitches;
  options.response_shape =
      args.response_shape == "monotone" ? ResponseShape::kMonotone : ResponseShape::kExponential;
  options.response_segments = args.response_segments;
  CalibrationFit fit;
  std::optional<PiecewiseLinear> table;
  try {
    fit = FitCalibration(recording, options);
    if (args.response_table) {
      fit = TareOffsets(recording, fit);  // the table is measured from the tare's offsets
      table = FitResponseTable(recording, fit);
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << "vtpipe calibrate: " << (args.sim ? "--sim" : args.csv) << ": " << e.what()
              << "\n";
    return kExitBadConfig;
  }
  if (args.json) {
    PrintJson(fit, has_truth ? &truth : nullptr);
  } else {
    PrintText(fit, has_truth ? &truth : nullptr);
  }
  if (!args.out.empty()) {
    try {
      WriteCalibrationFile(args.out, table ? ToCalibrationDataWithTable(fit, *table, options)
                                           : ToCalibrationData(fit, options));
    } catch (const std::exception& e) {
      std::cerr << "vtpipe calibrate: " << args.out << ": " << e.what() << "\n";
      return kExitBadConfig;
    }
    if (!args.json) std::printf("wrote %s\n", args.out.c_str());
  }
  return kExitOk;
}

}  // namespace vtp::cli
