#pragma once
/// @file
/// The metrics of a running graph as a table (the live view of `vtpipe run`) or as
/// JSON (`--stats-json`).

#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/graph.h"

namespace vtp {

/// A stage's messages, the table's `msgs` and JSON's `messages`: for a source, what it
/// emitted (the most on any one connected output; a source polling a transport, such as
/// DdsSubscribe, emits none or many per Process call), else, or for a source with no
/// connected output, its Process calls (one per message read).
std::uint64_t MessagesOf(const Stage& stage);

class StatsReporter {
 public:
  explicit StatsReporter(const Graph& graph);

  /// A fixed-width table of every stage and edge. Rates are over the time since the
  /// previous call (the whole run on the first); a stage's `msgs` and `rate_hz` count
  /// MessagesOf.
  std::string Table(std::int64_t elapsed_ns);

  /// The whole run's metrics as one JSON document (compact, one line and a newline).
  /// Numbers are JSON numbers, written to round trip; a non-finite double is null.
  std::string Json(std::int64_t elapsed_ns, const std::string& failure_stage = "",
                   const std::string& failure_message = "") const;

 private:
  const Graph* graph_;
  std::int64_t previous_ns_ = 0;
  std::vector<std::uint64_t> previous_processed_;
  std::vector<std::uint64_t> previous_popped_;
};

}  // namespace vtp
