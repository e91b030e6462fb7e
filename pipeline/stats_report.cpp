#include "pipeline/stats_report.h"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <utility>

#include <nlohmann/json.hpp>

namespace vtp {

namespace {

/// The stage's own counters, and for a paced source whose group learned its wake-up, the
/// time it spun before deadlines and the margin it asks to wake early by.
std::vector<Stage::NamedCount> CountersOf(const Stage& stage) {
  std::vector<Stage::NamedCount> counters = stage.ExtraCounters();
  const StageMetrics& m = stage.metrics();
  if (m.wake_margin_ns.Get() > 0) {
    counters.push_back({"wake_spin_ns", m.wake_spin_ns.Get()});
    counters.push_back({"wake_margin_ns", m.wake_margin_ns.Get()});
  }
  return counters;
}

std::string FormatNs(std::uint64_t ns) {
  char buffer[32];
  if (ns < 10'000) {
    std::snprintf(buffer, sizeof buffer, "%lluns", static_cast<unsigned long long>(ns));
  } else if (ns < 10'000'000) {
    std::snprintf(buffer, sizeof buffer, "%.1fus", static_cast<double>(ns) / 1e3);
  } else {
    std::snprintf(buffer, sizeof buffer, "%.1fms", static_cast<double>(ns) / 1e6);
  }
  return buffer;
}

nlohmann::ordered_json Summary(const LatencySummary& s) {
  return {{"count", s.count},   {"mean_ns", s.mean_ns}, {"p50_ns", s.p50_ns},
          {"p99_ns", s.p99_ns}, {"p999_ns", s.p999_ns}, {"max_ns", s.max_ns}};
}

double Rate(std::uint64_t now, std::uint64_t before, std::int64_t interval_ns) {
  return interval_ns > 0
             ? static_cast<double>(now - before) * 1e9 / static_cast<double>(interval_ns)
             : 0.0;
}

}  // namespace

std::uint64_t MessagesOf(const Stage& stage) {
  if (!stage.is_source()) return stage.metrics().processed.Get();
  bool connected = false;
  std::uint64_t most = 0;
  for (const OutputPortBase* out : stage.outputs()) {
    if (out->edges().empty()) continue;
    connected = true;
    most = std::max(most, out->edges().front()->metrics().pushed.Get());
  }
  return connected ? most : stage.metrics().processed.Get();
}

StatsReporter::StatsReporter(const Graph& graph)
    : graph_(&graph),
      previous_processed_(graph.stages().size(), 0),
      previous_popped_(graph.edges().size(), 0) {}

std::string StatsReporter::Table(std::int64_t elapsed_ns) {
  const std::int64_t interval = elapsed_ns - previous_ns_;
  previous_ns_ = elapsed_ns;
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line, "%-22s %10s %9s %9s %9s %9s %9s %6s %6s\n", "stage", "msgs",
                "rate_hz", "proc_p50", "proc_p99", "lat_p50", "lat_p99", "late", "bad");
  out << line;
  const auto& stages = graph_->stages();
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const StageMetrics& m = stages[i]->metrics();
    const std::uint64_t n = MessagesOf(*stages[i]);
    const LatencySummary proc = m.process_ns.Summarize();
    const LatencySummary lat = m.latency_ns.Summarize();
    std::snprintf(line, sizeof line, "%-22.22s %10llu %9.1f %9s %9s %9s %9s %6llu %6llu\n",
                  stages[i]->name().c_str(), static_cast<unsigned long long>(n),
                  Rate(n, previous_processed_[i], interval), FormatNs(proc.p50_ns).c_str(),
                  FormatNs(proc.p99_ns).c_str(), FormatNs(lat.p50_ns).c_str(),
                  FormatNs(lat.p99_ns).c_str(),
                  static_cast<unsigned long long>(m.late_frames.Get()),
                  static_cast<unsigned long long>(m.bad_inputs.Get()));
    out << line;
    previous_processed_[i] = n;
    const std::vector<Stage::NamedCount> extra = CountersOf(*stages[i]);
    if (!extra.empty()) {
      out << "  " << stages[i]->name() << ":";
      for (const Stage::NamedCount& c : extra) out << " " << c.name << " " << c.value;
      out << "\n";
    }
  }
  std::snprintf(line, sizeof line, "%-40s %11s %9s %7s %7s %9s %9s %9s\n", "edge", "overflow",
                "rate_hz", "depth", "hwm", "dropped", "lat_p50", "lat_p99");
  out << line;
  const auto& edges = graph_->edges();
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const EdgeMetrics& m = edges[i]->metrics();
    const std::uint64_t popped = m.popped.Get();
    const LatencySummary lat = m.latency_ns.Summarize();
    std::snprintf(line, sizeof line, "%-40.40s %11s %9.1f %7zu %7llu %9llu %9s %9s\n",
                  edges[i]->name().c_str(), std::string(OverflowName(edges[i]->overflow())).c_str(),
                  Rate(popped, previous_popped_[i], interval), edges[i]->SizeApprox(),
                  static_cast<unsigned long long>(m.depth_high_water.Get()),
                  static_cast<unsigned long long>(m.dropped_oldest.Get() + m.dropped_newest.Get()),
                  FormatNs(lat.p50_ns).c_str(), FormatNs(lat.p99_ns).c_str());
    out << line;
    previous_popped_[i] = popped;
  }
  return out.str();
}

std::string StatsReporter::Json(std::int64_t elapsed_ns, const std::string& failure_stage,
                                const std::string& failure_message) const {
  using nlohmann::ordered_json;
  const double seconds = static_cast<double>(elapsed_ns) / 1e9;
  const auto rate = [seconds](std::uint64_t n) {
    return seconds > 0 ? static_cast<double>(n) / seconds : 0.0;
  };
  ordered_json out;
  out["graph"] = graph_->name();
  out["clock"] = ClockModeName(graph_->clock_mode());
  out["elapsed_s"] = seconds;
  out["failure"] = failure_stage.empty()
                       ? ordered_json(nullptr)
                       : ordered_json{{"stage", failure_stage}, {"message", failure_message}};
  ordered_json& stages = out["stages"] = ordered_json::array();
  for (const Stage* s : graph_->stages()) {
    const StageMetrics& m = s->metrics();
    ordered_json stage;
    stage["name"] = s->name();
    stage["kind"] = s->kind();
    stage["processed"] = m.processed.Get();
    stage["messages"] = MessagesOf(*s);
    stage["rate_hz"] = rate(MessagesOf(*s));
    stage["bad_inputs"] = m.bad_inputs.Get();
    stage["late_frames"] = m.late_frames.Get();
    const std::vector<Stage::NamedCount> extra = CountersOf(*s);
    if (!extra.empty()) {
      ordered_json& counters = stage["counters"] = ordered_json::object();
      for (const Stage::NamedCount& c : extra) counters[std::string(c.name)] = c.value;
    }
    stage["process_ns"] = Summary(m.process_ns.Summarize());
    stage["latency_ns"] = Summary(m.latency_ns.Summarize());
    stages.push_back(std::move(stage));
  }
  ordered_json& edges = out["edges"] = ordered_json::array();
  for (const auto& e : graph_->edges()) {
    const EdgeMetrics& m = e->metrics();
    ordered_json edge;
    edge["name"] = e->name();
    edge["overflow"] = OverflowName(e->overflow());
    edge["capacity"] = e->capacity();
    edge["pushed"] = m.pushed.Get();
    edge["popped"] = m.popped.Get();
    edge["rate_hz"] = rate(m.popped.Get());
    edge["depth_high_water"] = m.depth_high_water.Get();
    edge["dropped_oldest"] = m.dropped_oldest.Get();
    edge["dropped_newest"] = m.dropped_newest.Get();
    edge["latency_ns"] = Summary(m.latency_ns.Summarize());
    edges.push_back(std::move(edge));
  }
  // Invalid UTF-8 in a name (YAML accepts any bytes) is written as U+FFFD, not thrown.
  return out.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

}  // namespace vtp
