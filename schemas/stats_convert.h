#pragma once
/// @file
/// The run's metrics (pipeline/metrics.h, as pipeline/stats_report.h reports them) as a
/// vtp.v1.Stats message (schemas/vtp/stats.proto), for DDS and .vtlog files.

#include <cstdint>
#include <string>

#include "pipeline/graph.h"
#include "pipeline/metrics.h"
#include "vtp/stats.pb.h"

namespace vtp {

void ToProto(const LatencySummary& in, v1::LatencySummary* out);
/// Always succeeds (every field is a plain number); kept for symmetry with the others.
bool FromProto(const v1::LatencySummary& in, LatencySummary* out);

/// One stage's counters; rates over `elapsed_ns` (0 when it is not positive).
void StageStatsToProto(const Stage& stage, std::int64_t elapsed_ns, v1::StageStats* out);
/// One edge's counters, with its depth at the time of the call.
void EdgeStatsToProto(const EdgeBase& edge, std::int64_t elapsed_ns, v1::EdgeStats* out);

/// A snapshot of every stage (topological order) and edge of `graph` after `elapsed_ns`
/// of running: the same numbers as StatsReporter::Json. `failure` is set when
/// `failure_stage` is not empty. The header is left to the caller. Safe while the graph
/// runs (counters are read with relaxed loads).
void StatsToProto(const Graph& graph, std::int64_t elapsed_ns, v1::Stats* out,
                  const std::string& failure_stage = "", const std::string& failure_message = "");

}  // namespace vtp
