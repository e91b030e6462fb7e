#include "schemas/stats_convert.h"

namespace vtp {

namespace {

double Rate(std::uint64_t count, std::int64_t elapsed_ns) {
  return elapsed_ns > 0 ? static_cast<double>(count) * 1e9 / static_cast<double>(elapsed_ns) : 0;
}

}  // namespace

void ToProto(const LatencySummary& in, v1::LatencySummary* out) {
  out->set_count(in.count);
  out->set_mean_ns(in.mean_ns);
  out->set_p50_ns(in.p50_ns);
  out->set_p99_ns(in.p99_ns);
  out->set_p999_ns(in.p999_ns);
  out->set_max_ns(in.max_ns);
}

bool FromProto(const v1::LatencySummary& in, LatencySummary* out) {
  out->count = in.count();
  out->mean_ns = in.mean_ns();
  out->p50_ns = in.p50_ns();
  out->p99_ns = in.p99_ns();
  out->p999_ns = in.p999_ns();
  out->max_ns = in.max_ns();
  return true;
}

void StageStatsToProto(const Stage& stage, std::int64_t elapsed_ns, v1::StageStats* out) {
  const StageMetrics& m = stage.metrics();
  out->set_name(stage.name());
  out->set_kind(std::string(stage.kind()));
  const std::uint64_t processed = m.processed.Get();
  out->set_processed(processed);
  out->set_rate_hz(Rate(processed, elapsed_ns));
  out->set_bad_inputs(m.bad_inputs.Get());
  out->set_late_frames(m.late_frames.Get());
  ToProto(m.process_ns.Summarize(), out->mutable_process_ns());
  ToProto(m.latency_ns.Summarize(), out->mutable_latency_ns());
}

void EdgeStatsToProto(const EdgeBase& edge, std::int64_t elapsed_ns, v1::EdgeStats* out) {
  const EdgeMetrics& m = edge.metrics();
  out->set_name(edge.name());
  out->set_overflow(std::string(OverflowName(edge.overflow())));
  out->set_capacity(edge.capacity());
  out->set_pushed(m.pushed.Get());
  const std::uint64_t popped = m.popped.Get();
  out->set_popped(popped);
  out->set_rate_hz(Rate(popped, elapsed_ns));
  out->set_depth(edge.SizeApprox());
  out->set_depth_high_water(m.depth_high_water.Get());
  out->set_dropped_oldest(m.dropped_oldest.Get());
  out->set_dropped_newest(m.dropped_newest.Get());
  ToProto(m.latency_ns.Summarize(), out->mutable_latency_ns());
}

void StatsToProto(const Graph& graph, std::int64_t elapsed_ns, v1::Stats* out,
                  const std::string& failure_stage, const std::string& failure_message) {
  out->set_graph(graph.name());
  out->set_clock(std::string(ClockModeName(graph.clock_mode())));
  out->set_elapsed_s(static_cast<double>(elapsed_ns) / 1e9);
  if (failure_stage.empty()) {
    out->clear_failure();
  } else {
    out->mutable_failure()->set_stage(failure_stage);
    out->mutable_failure()->set_message(failure_message);
  }
  out->clear_stages();
  for (const Stage* stage : graph.stages())
    StageStatsToProto(*stage, elapsed_ns, out->add_stages());
  out->clear_edges();
  for (const auto& edge : graph.edges()) EdgeStatsToProto(*edge, elapsed_ns, out->add_edges());
}

}  // namespace vtp
