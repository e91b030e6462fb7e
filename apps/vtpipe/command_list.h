#pragma once
/// @file
/// How a subcommand that lives in its own file joins `vtpipe`: a Register*Command(app,
/// commands) function adds its CLI11 subcommand and what runs when it is chosen.

#include <functional>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

namespace vtp::cli {

/// Subcommands and their actions; the action returns the exit code (commands.h).
using CommandList = std::vector<std::pair<CLI::App*, std::function<int()>>>;

}  // namespace vtp::cli
