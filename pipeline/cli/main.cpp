// The `vtpipe` command: run, validate and list stage kinds.
#include <CLI/CLI.hpp>

#include "pipeline/cli/commands.h"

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
  run_cmd->add_option("--set", run.overrides, "override a parameter: stage.param=value");
  run_cmd->add_option("--stats-json", run.stats_json, "write the run's metrics as JSON here");
  run_cmd->add_flag("--free-run", run.free_run, "sources ignore their rate (throughput)");
  run_cmd->add_option("--refresh", run.refresh_s, "seconds between stats updates")
      ->check(CLI::PositiveNumber);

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

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : vtp::cli::kExitBadConfig;
  }
  if (*run_cmd) return vtp::cli::Run(run);
  if (*validate_cmd) return vtp::cli::Validate(validate_graph, validate_overrides);
  if (*stages_cmd) return vtp::cli::Stages(stages_json);
  return vtp::cli::kExitBadConfig;
}
