// Runs a vtpipe graph from another application: load, check, run N frames, report.
//   graph_runner GRAPH FRAMES
#include <cstdio>
#include <cstdlib>
#include <string>

#include "pipeline/executor.h"
#include "stages/builtin_catalog.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: graph_runner GRAPH FRAMES\n");
    return 2;
  }
  std::unique_ptr<vtp::Graph> graph;
  try {
    graph = vtp::Graph::Load(argv[1], vtp::BuiltinCatalog());
  } catch (const vtp::GraphError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  vtp::RunOptions options;
  options.max_frames = std::atoll(argv[2]);
  vtp::Executor executor(*graph, options);
  executor.Start();
  executor.Join();
  for (const vtp::Stage* stage : graph->stages()) {
    std::printf("%s processed %llu\n", stage->name().c_str(),
                static_cast<unsigned long long>(stage->metrics().processed.Get()));
  }
  return executor.failure() ? 1 : 0;
}
