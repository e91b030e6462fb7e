#pragma once
/// @file
/// `vtpipe view LOG.vtlog [--listen [ADDR:]PORT] [--speed X] [--loop]`: serves a
/// recording through the live view's server, paced by its timestamps (docs/view.md).

#include "apps/vtpipe/command_list.h"

namespace vtp::cli {

void RegisterViewCommand(CLI::App& app, CommandList& commands);

}  // namespace vtp::cli
