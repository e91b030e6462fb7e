#pragma once
/// @file
/// dds_bench --codec: the per-sample CPU steps of vtpipe's DDS path without DDS, for
/// ContactSet and Twist, the hand-written codec next to the generic protobuf path.

namespace dds_bench {

/// Prints one line per type (ns per sample, the fastest of 10 blocks).
void ProfileCodecs();

}  // namespace dds_bench
