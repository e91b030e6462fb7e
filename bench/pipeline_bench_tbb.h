#pragma once
/// @file
/// The TBB variant of bench/pipeline_bench: the same algorithms (pipeline_bench_finger.h)
/// wired with tbb::flow::graph as a TBB user would.
///
/// Per finger: limiter_node (kCapacity frames in flight, released by the publish node,
/// or by a stage that produced nothing) → calibration (multifunction_node: nothing while
/// taring) → features (multifunction_node) → broadcast to the tactile and the visual
/// servo (function_nodes) → join_node (queueing: the two twists of one frame) → fusion →
/// publish (function_node, DDS write). Every node is serial: the algorithms keep state.
/// The camera's object pose and the kinematics' sensor poses are overwrite_nodes that
/// the visual servo reads with try_get (TBB's sample-and-hold); a thread puts them at
/// 30 Hz, the first ones before the first tactile frame.
///
/// Paced runs: one std::thread per sensor (as a driver's callback thread would) puts
/// each frame at its deadline into the graph; free-running runs: an input_node per
/// finger. The graph runs in a task_arena of 2 threads with no slot reserved for the
/// caller (global_control allows the 2 workers), the same 2 compute threads vtpipe uses.

#include "bench/pipeline_bench_common.h"

namespace vtp::bench {

RunResult RunTbb(const RunSpec& spec);

}  // namespace vtp::bench
