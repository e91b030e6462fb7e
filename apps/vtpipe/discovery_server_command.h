#pragma once
/// @file
/// `vtpipe discovery-server --listen ADDR:PORT [--id N] [--domain D]`: a Fast DDS
/// discovery SERVER participant in this process, until SIGINT or SIGTERM, for graphs and
/// tools started with `discovery: {server: ...}` / `--discovery-server`
/// (dds/discovery_server.h, docs/multi_host.md).

#include "apps/vtpipe/command_list.h"

namespace vtp::cli {

void RegisterDiscoveryServerCommand(CLI::App& app, CommandList& commands);

}  // namespace vtp::cli
