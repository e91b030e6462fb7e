#pragma once
/// @file
/// The graph file's `view:` section: {listen, streams: [stage.port, ...], ...} becomes
/// one View stage "view" in group `view` (wait: poll, unless the section names a group),
/// with an input per stream over edges that drop the oldest message when full (16
/// messages unless the section says otherwise), so the graph never waits for it.
/// Without `streams` it offers every output of the graph of a type View shows (every
/// published and recorded stream among them). The section's other keys are View's
/// parameters (view.h).
///
///   view: {listen: "127.0.0.1:8765", max_rate_hz: 30}

#include "pipeline/graph_section.h"

namespace vtp {

GraphSection ViewSection();

}  // namespace vtp
