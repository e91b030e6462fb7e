// `vtpipe plot`: draws the figures apps/plot can make from a .vtlog and says which.
#include "apps/vtpipe/plot_command.h"

#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "apps/plot/plot_log.h"
#include "apps/vtpipe/commands.h"

namespace vtp::cli {

namespace {

struct PlotArgs {
  std::string log;
  std::string out;
  std::optional<double> desired_force_n;
};

int Plot(const PlotArgs& args) {
  plot::PlotOptions options{args.log, args.out, {args.desired_force_n}};
  try {
    const plot::PlotResult result = plot::PlotLog(options);
    for (const std::string& w : result.warnings) std::cerr << "vtpipe plot: warning: " << w << "\n";
    for (const std::string& path : result.written) std::cout << "wrote " << path << "\n";
    return kExitOk;
  } catch (const plot::PlotError& e) {
    std::cerr << "vtpipe plot: " << e.what() << "\n";
    return kExitBadConfig;
  }
}

}  // namespace

void RegisterPlotCommand(CLI::App& app, CommandList& commands) {
  auto args = std::make_shared<PlotArgs>();
  CLI::App* plot = app.add_subcommand(
      "plot",
      "draw PNG figures of a .vtlog recording (docs/plot.md): forces.png, errors.png,\n"
      "phases.png, cloud.png, disturbance.png, each when the log has the streams it needs");
  plot->add_option("log", args->log, "the .vtlog file")->required();
  plot->add_option("--out", args->out, "directory for the PNGs (made if missing)")->required();
  plot->add_option("--desired-force", args->desired_force_n,
                   "desired normal force, N, drawn when no GripperCommand stream carries one");
  commands.emplace_back(plot, [args] { return Plot(*args); });
}

}  // namespace vtp::cli
