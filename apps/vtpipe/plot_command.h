#pragma once
/// @file
/// `vtpipe plot LOG --out DIR [--desired-force N]`: PNG figures of a .vtlog recording
/// (apps/plot, docs/plot.md).

#include "apps/vtpipe/command_list.h"

namespace vtp::cli {

void RegisterPlotCommand(CLI::App& app, CommandList& commands);

}  // namespace vtp::cli
