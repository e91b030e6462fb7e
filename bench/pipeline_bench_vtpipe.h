#pragma once
/// @file
/// The vtpipe variant of bench/pipeline_bench: the whole chain as a graph file, loaded
/// with Graph::FromText and run by the Executor under `clock: realtime`.

#include <string>

#include "bench/pipeline_bench_common.h"

namespace vtp::bench {

/// The graph text of a run (printed with --print_graph).
std::string VtpipeGraphYaml(const RunSpec& spec);

/// Loads and runs the graph until both tactile sources have emitted their frames and
/// everything is published.
RunResult RunVtpipe(const RunSpec& spec);

}  // namespace vtp::bench
