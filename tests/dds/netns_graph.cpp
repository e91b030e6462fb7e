// The sensor half of a graph for the two-host test (netns_test.sh): loads a graph YAML
// with the built-in stages plus DdsPublish, runs it for DURATION_S seconds and reports
// how many samples each DdsPublish stage wrote. Exit 0 when every DdsPublish published
// something and no stage failed.
//
//   netns_graph GRAPH.yaml DURATION_S

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <thread>

#include "pipeline/catalog.h"
#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "stages/builtin_catalog.h"
#include "stages/dds/dds_publish.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: netns_graph GRAPH.yaml DURATION_S\n");
    return 2;
  }
  try {
    vtp::Catalog catalog = vtp::BuiltinCatalog();
    if (catalog.Find(vtp::io::DdsPublish::kKind) == nullptr) catalog.Add<vtp::io::DdsPublish>();
    std::unique_ptr<vtp::Graph> graph = vtp::Graph::Load(argv[1], catalog);
    vtp::RunOptions options;
    options.duration_s = std::atof(argv[2]);
    vtp::Executor executor(*graph, options);
    executor.Start();
    while (!executor.finished()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    executor.Join();
    if (const auto failure = executor.failure()) {
      std::fprintf(stderr, "netns_graph: stage %s failed: %s\n", failure->stage.c_str(),
                   failure->message.c_str());
      return 1;
    }
    int publishers = 0;
    bool all_published = true;
    for (const auto& stage : graph->stages()) {
      const auto* publish = dynamic_cast<const vtp::io::DdsPublish*>(stage);
      if (publish == nullptr) continue;
      ++publishers;
      std::printf("netns_graph: %s published %llu samples (%s)\n", publish->name().c_str(),
                  static_cast<unsigned long long>(publish->published()),
                  publish->dds_type_name().c_str());
      all_published = all_published && publish->published() > 0;
    }
    return publishers > 0 && all_published ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "netns_graph: %s\n", e.what());
    return 1;
  }
}
