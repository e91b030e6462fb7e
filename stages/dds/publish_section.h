#pragma once
/// @file
/// The graph file's `publish:` section: each entry {from, topic, qos, ...} becomes a
/// DdsPublish stage "publish:<topic>" reading the port `from`, in group `dds` unless the
/// entry names one, over a drop_oldest edge (a slow network never stalls the sensor
/// path). The entry's other keys are DdsPublish's parameters (`domain` sets domain_id).

#include "pipeline/graph_section.h"

namespace vtp::io {

GraphSection PublishSection();

}  // namespace vtp::io
