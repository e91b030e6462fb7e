#pragma once
// The soak's live view (bench/soak.cpp --view): a `view:` section serving the soak's
// contact sets, twists and the left array's calibrated frames on a free loopback port,
// and one ws_drain_client (bench/view/ws_drain_client.cpp) subscribed to every channel
// for the whole run, so that the view's costs and drops are part of the soak: the
// messages the client received, the frames the server dropped on the client's full
// queue (client_drops) and the drops on the view's own drop_oldest input edges.

#include <sys/types.h>

#include <cstdint>
#include <mutex>
#include <string>

#include "pipeline/graph.h"

namespace vtp::bench {

/// The graph file's `view:` section for the soak (appended to its YAML).
std::string SoakViewSection();

class SoakViewClient {
 public:
  /// Before the executor starts: learns the URL from the View stage "view" of `graph`.
  SoakViewClient(Graph& graph, std::string drain_client, std::string output_path);
  ~SoakViewClient();
  /// After the executor started: waits (up to 10 s) for the server's URL and starts the
  /// client for `seconds` (it also stops when the server closes). False on failure.
  bool Launch(double seconds);
  /// After the graph stopped: waits for the client, prints its report and the view's
  /// counters. False when the client received nothing or failed.
  bool Finish(const Graph& graph);

 private:
  Graph& graph_;
  std::string drain_client_;
  std::string output_path_;
  std::mutex mutex_;
  std::string url_;  // guarded by mutex_
  pid_t pid_ = -1;
};

}  // namespace vtp::bench
