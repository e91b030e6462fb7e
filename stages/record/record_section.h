#pragma once
/// @file
/// The graph file's `record:` section: {path, streams: [stage.port, ...], ...} becomes
/// one Record stage "record" with an input per stream, named like the stream, in group
/// `record` unless the section names one, over lossless (`block`) edges of 1024 unless
/// the section says otherwise. The section's other keys are Record's parameters.

#include "pipeline/graph_section.h"

namespace vtp {

GraphSection RecordSection();

}  // namespace vtp
