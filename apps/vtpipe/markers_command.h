#pragma once
/// @file
/// `vtpipe markers IMAGE... --camera FILE --dict NAME --size-m S [--json]`: detects
/// fiducial markers in image files and prints, per marker, its id, corners, pose
/// (quaternion and translation of X_CM) and RMS reprojection error.

#include <CLI/CLI.hpp>

#include "apps/vtpipe/command_list.h"

namespace vtp::cli {

void RegisterMarkersCommand(CLI::App& app, CommandList& commands);

}  // namespace vtp::cli
