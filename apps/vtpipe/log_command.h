#pragma once
/// @file
/// `vtpipe log info FILE` and `vtpipe log dump FILE [--stream S] [--json]`: what a
/// .vtlog file holds, decoded with the schemas it carries.

#include "apps/vtpipe/command_list.h"

namespace vtp::cli {

void RegisterLogCommand(CLI::App& app, CommandList& commands);

}  // namespace vtp::cli
