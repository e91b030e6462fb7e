#pragma once
/// @file
/// The live view in `vtpipe run` and `vtpipe view`: turning it on from the command line,
/// and handing each View stage of a loaded graph what only the command knows (the
/// graph's stats, its name and clock).

#include <string>
#include <vector>

#include "pipeline/executor.h"
#include "pipeline/graph.h"
#include "stages/view/view.h"

namespace vtp::cli {

/// The graph file's text with the live view on at `listen` ([ADDR:]PORT): a `view:`
/// section is appended when the file has none; when it has one, `overrides` gets
/// view.listen=`listen` instead. Empty `listen`: the text as it is.
std::string WithLiveView(const std::string& text, const std::string& listen,
                         std::vector<std::string>& overrides);

/// Every View stage of `graph`.
std::vector<View*> ViewStages(Graph& graph);

/// Gives each View of `graph` the run's stats ("/vtp/stats", read from `executor`'s
/// elapsed time), the graph's name and clock as serverInfo metadata, and a note on
/// stderr with its URLs once it listens. Before Start.
void ConnectViews(Graph& graph, const Executor& executor);

/// "live view at http://127.0.0.1:8765/ (Foxglove: open connection ws://127.0.0.1:8765)".
std::string LiveViewNote(const std::string& ws_url);

}  // namespace vtp::cli
