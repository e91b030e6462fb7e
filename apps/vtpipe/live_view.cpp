#include "apps/vtpipe/live_view.h"

#include <iostream>

#include <yaml-cpp/yaml.h>

#include "schemas/stats_convert.h"
#include "vtp/stats.pb.h"

namespace vtp::cli {

std::string WithLiveView(const std::string& text, const std::string& listen,
                         std::vector<std::string>& overrides) {
  if (listen.empty()) return text;
  bool has_view = false;
  try {
    const YAML::Node root = YAML::Load(text);
    has_view = root.IsMap() && root["view"];
  } catch (const YAML::Exception&) {
    return text;  // the loader reports the file's own syntax error
  }
  if (has_view) {
    overrides.push_back("view.listen=" + listen);
    return text;
  }
  // A flow map on a line of its own at the end: a new top-level key of a block map,
  // whatever the file's last line was (the loader checks the value as any other).
  YAML::Emitter quoted;
  quoted << YAML::DoubleQuoted << listen;
  return text + "\nview: {listen: " + quoted.c_str() + "}\n";
}

std::vector<View*> ViewStages(Graph& graph) {
  std::vector<View*> views;
  for (Stage* stage : graph.stages()) {
    if (auto* view = dynamic_cast<View*>(stage)) views.push_back(view);
  }
  return views;
}

void ConnectViews(Graph& graph, const Executor& executor) {
  const std::string clock(ClockModeName(graph.clock_mode()));
  for (View* view : ViewStages(graph)) {
    view->SetMetadata({{"graph", graph.name()}, {"clock", clock}});
    view->SetStatsSource(
        [&graph, &executor](v1::Stats& out) { StatsToProto(graph, executor.ElapsedNs(), &out); });
    view->SetOnListening(
        [](const std::string& url) { std::cerr << "vtpipe: " << LiveViewNote(url) << std::endl; });
  }
}

std::string LiveViewNote(const std::string& ws_url) {
  return "live view at http" + ws_url.substr(2) + "/ (Foxglove: open connection " + ws_url + ")";
}

}  // namespace vtp::cli
