// The `vtpipe` command: run, validate and list stage kinds.
#include <CLI/CLI.hpp>

#include "apps/vtpipe/command_list.h"
#include "apps/vtpipe/commands.h"
#include "apps/vtpipe/dds_commands.h"
#include "apps/vtpipe/discovery_server_command.h"
#include "apps/vtpipe/log_command.h"
#include "apps/vtpipe/markers_command.h"
#include "apps/vtpipe/plot_command.h"
#include "apps/vtpipe/security_command.h"
#include "apps/vtpipe/track_command.h"
#include "apps/vtpipe/view_command.h"

int main(int argc, char** argv) {
  CLI::App app{
      "vtpipe: a visuo-tactile dataflow pipeline.\n"
      "Exit codes: 0 ok (also on SIGINT/SIGTERM), 1 a stage failed, 2 bad graph or usage."};
  app.require_subcommand(1);

  vtp::cli::RunArgs run;
  CLI::App* run_cmd = app.add_subcommand("run", "run a graph file and show live stats");
  run_cmd->add_option("graph", run.graph, "graph YAML file")->required();
  run_cmd->add_option("--duration", run.duration_s, "stop after S seconds of graph time")
      ->check(CLI::NonNegativeNumber);
  run_cmd->add_option("--frames", run.frames, "each source stops after N frames")
      ->check(CLI::NonNegativeNumber);
  run_cmd->add_option("--set", run.overrides,
                      "override a parameter: stage.param=value, or the clock: clock=realtime");
  run_cmd->add_option("--stats-json", run.stats_json, "write the run's metrics as JSON here");
  run_cmd->add_flag("--free-run", run.free_run, "sources ignore their rate (throughput)");
  run_cmd->add_flag("--no-rt", run.no_rt,
                    "ignore the groups' priority and lock_memory (no real-time rights needed)");
  run_cmd->add_option("--refresh", run.refresh_s, "seconds between stats updates")
      ->check(CLI::PositiveNumber);
  run_cmd->add_option("--view", run.view,
                      "serve the live view on [ADDR:]PORT (loopback unless ADDR is given): the "
                      "page at http://ADDR:PORT/, Foxglove at ws://ADDR:PORT (docs/view.md)");

  std::string validate_graph;
  std::vector<std::string> validate_overrides;
  CLI::App* validate_cmd =
      app.add_subcommand("validate", "check a graph file; print every problem, exit 2 if any");
  validate_cmd->add_option("graph", validate_graph, "graph YAML file")->required();
  validate_cmd->add_option("--set", validate_overrides, "override a parameter: stage.param=value");

  bool stages_json = false;
  CLI::App* stages_cmd =
      app.add_subcommand("stages", "list every stage kind with its ports and parameters");
  stages_cmd->add_flag("--json", stages_json, "print JSON");

  vtp::cli::CalibrateArgs calib;
  CLI::App* calibrate_cmd = app.add_subcommand(
      "calibrate",
      "fit per-taxel gain, offset, drift, crosstalk ratio and saturation from known loads\n"
      "(sparse Gauss-Newton, SPQR; see stages/tactile/calibration_fit.h). Input: --sim, or\n"
      "--csv FILE: one frame a line, load_id,t_s,known_kind,known_value,taxel_0..taxel_{N-1}\n"
      "(raw counts, row-major); known_kind uniform (known_value Pa on every taxel) or field\n"
      "(known_value x the companion --pressure row load_id,p_0..p_{N-1} in Pa). Lines with\n"
      "'#' and a header starting load_id are skipped. Exit 2 on bad input (file:line).");
  calibrate_cmd->add_flag("--sim", calib.sim,
                          "record the session from TactileSim: uniform steps, then presses");
  calibrate_cmd->add_option("--set", calib.overrides, "--sim: TactileSim parameter name=value");
  calibrate_cmd->add_option("--csv", calib.csv, "recording CSV (layout above)");
  calibrate_cmd->add_option("--pressure", calib.pressure_csv,
                            "companion CSV of known per-taxel pressure fields");
  calibrate_cmd->add_option("--rows", calib.rows, "--csv: taxel rows");
  calibrate_cmd->add_option("--cols", calib.cols, "--csv: taxel columns");
  calibrate_cmd->add_option("--sensor-id", calib.sensor_id, "--csv: sensor id for the file");
  calibrate_cmd->add_flag("--wrap-columns", calib.wrap_columns,
                          "--csv: cylinder, first and last columns are neighbours");
  calibrate_cmd->add_flag("--inverted", calib.inverted, "--csv: counts fall with pressure");
  calibrate_cmd->add_option("--out", calib.out, "write the calibration file (YAML) here");
  calibrate_cmd->add_flag("--json", calib.json, "print the fit as JSON");
  calibrate_cmd->add_flag("--no-coupling", calib.no_coupling, "do not fit crosstalk");
  calibrate_cmd->add_flag("--no-saturation", calib.no_saturation, "fit a linear response");
  calibrate_cmd->add_flag("--no-drift", calib.no_drift, "do not fit per-taxel drift");
  calibrate_cmd->add_flag("--scan-ghost", calib.scan_ghost,
                          "also fit a row-scanned array's ghost (one-sided, one column back)");
  calibrate_cmd->add_flag("--lab-session", calib.lab_session,
                          "--sim: record a lab session through the sensor itself (zero load, "
                          "bladder steps up and down, flat-punch presses; history kept)");
  calibrate_cmd->add_flag("--response-table", calib.response_table,
                          "replace the exponential response curve by a table fitted from the "
                          "uniform loads (a sensor whose saturation has another shape)");
  calibrate_cmd
      ->add_option("--crosstalk-kernel", calib.crosstalk_kernel_pitches,
                   "fit the crosstalk as a kernel, one coefficient per neighbour offset within "
                   "this many pitches (distance-dependent and one-sided coupling), instead of "
                   "the 4-neighbour ratio (the file gets crosstalk: {kernel: ...})")
      ->check(CLI::Range(0.0, 8.0));
  calibrate_cmd
      ->add_option("--response-shape", calib.response_shape,
                   "the fit's pressure-to-counts response: exponential (default: one "
                   "saturation pressure) or monotone (a flexible increasing curve of "
                   "--response-segments segments up to the session's largest load, fitted "
                   "with the gains and crosstalk; a saturation of another shape, e.g. tanh)")
      ->check(CLI::IsMember({"exponential", "monotone"}));
  calibrate_cmd
      ->add_option("--response-segments", calib.response_segments,
                   "--response-shape monotone: the curve's segments (default 8)")
      ->check(CLI::Range(1, 64));
  calibrate_cmd->add_option("--write-csv", calib.write_csv, "--sim: also save the recording");
  calibrate_cmd->add_option("--write-pressure", calib.write_pressure,
                            "--sim: and its pressure fields");
  calibrate_cmd->add_option("--levels", calib.levels, "--sim: uniform steps above zero")
      ->check(CLI::NonNegativeNumber);
  calibrate_cmd->add_option("--max-pa", calib.max_pa, "--sim: highest uniform pressure")
      ->check(CLI::PositiveNumber);
  calibrate_cmd
      ->add_option("--frames-per-level", calib.frames_per_level,
                   "--sim: frames at each uniform level")
      ->check(CLI::PositiveNumber);
  calibrate_cmd->add_option("--press-frames", calib.press_frames, "--sim: indenter frames")
      ->check(CLI::NonNegativeNumber);

  // Subcommands in files of their own (command_list.h), one line each.
  vtp::cli::CommandList commands;
  vtp::cli::RegisterMarkersCommand(app, commands);
  vtp::cli::RegisterLogCommand(app, commands);
  vtp::cli::RegisterDdsCommands(app, commands);
  vtp::cli::RegisterDiscoveryServerCommand(app, commands);
  vtp::cli::RegisterTrackCommand(app, commands);
  vtp::cli::RegisterPlotCommand(app, commands);
  vtp::cli::RegisterViewCommand(app, commands);
  vtp::cli::RegisterSecurityCommand(app, commands);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : vtp::cli::kExitBadConfig;
  }
  if (*run_cmd) return vtp::cli::Run(run);
  if (*validate_cmd) return vtp::cli::Validate(validate_graph, validate_overrides);
  if (*stages_cmd) return vtp::cli::Stages(stages_json);
  if (*calibrate_cmd) return vtp::cli::Calibrate(calib);
  for (const auto& [command, action] : commands) {
    if (*command) return action();
  }
  return vtp::cli::kExitBadConfig;
}
