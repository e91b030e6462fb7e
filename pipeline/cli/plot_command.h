#pragma once
/// @file
/// `vtpipe plot LOG --out DIR [--desired-force N]`: PNG figures of a .vtlog recording
/// (tools/plot, docs/plot.md).

#include "pipeline/cli/command_list.h"

namespace vtp::cli {

void RegisterPlotCommand(CLI::App& app, CommandList& commands);

}  // namespace vtp::cli
