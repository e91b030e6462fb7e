#pragma once
/// @file
/// `vtpipe track IMAGES... --init x,y,w,h[;x,y,w,h...] [--warp KIND] [--json]`: SSD
/// tracking of patches across an image sequence (stages/ssd/ssd_patch_tracker.h).

#include "apps/vtpipe/command_list.h"

namespace vtp::cli {

void RegisterTrackCommand(CLI::App& app, CommandList& commands);

}  // namespace vtp::cli
