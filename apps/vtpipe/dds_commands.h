#pragma once
/// @file
/// `vtpipe echo TOPIC` and `vtpipe topics` (dds_commands.cpp).

#include <CLI/CLI.hpp>

#include "apps/vtpipe/command_list.h"

namespace vtp::cli {

/// Adds `echo` and `topics`.
void RegisterDdsCommands(CLI::App& app, CommandList& commands);

}  // namespace vtp::cli
