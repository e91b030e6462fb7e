// `vtpipe view`: a recording played through a Replay stage into a View stage, both on a
// server the command owns, so that `--loop` replays without dropping the clients.
#include "apps/vtpipe/view_command.h"

#include <csignal>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "apps/vtpipe/commands.h"
#include "apps/vtpipe/live_view.h"
#include "pipeline/executor.h"
#include "record/log_reader.h"
#include "stages/builtin_catalog.h"
#include "stages/view/view_streams.h"
#include "view/web_files.h"
#include "wire/wire_type.h"

namespace vtp::cli {
namespace {

volatile std::sig_atomic_t g_view_stop = 0;
extern "C" void OnViewStop(int signal) { g_view_stop = signal; }

struct ViewArgs {
  std::string log;
  std::string listen = "127.0.0.1:8765";
  double speed = 1;
  bool loop = false;
  double wait_for_client_s = 0;
};

/// The graph that plays `streams` (recorded stream, in-process type) of the log into a
/// View offering them under the topics of the recorded run.
std::string ReplayGraph(const ViewArgs& args,
                        const std::vector<std::pair<std::string, std::string>>& streams) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << "view " + args.log;
  out << YAML::Key << "clock" << YAML::Value << "realtime";
  out << YAML::Key << "stages" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "replay" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "kind" << YAML::Value << "Replay";
  out << YAML::Key << "params" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "path" << YAML::Value << args.log;
  out << YAML::Key << "speed" << YAML::Value << args.speed;
  out << YAML::Key << "streams" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : streams) out << s.first;
  out << YAML::EndSeq << YAML::Key << "types" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : streams) out << s.second;
  out << YAML::EndSeq << YAML::EndMap << YAML::EndMap << YAML::EndMap;
  out << YAML::Key << "view" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "streams" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : streams) out << "replay." + s.first;
  out << YAML::EndSeq << YAML::Key << "topics" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : streams) out << view_internal::TopicOf(s.first);
  // Lossless into View: a recording has no deadline, so the replay waits for the view
  // rather than drop (a client that cannot keep up still drops at its own queue).
  out << YAML::EndSeq << YAML::Key << "capacity" << YAML::Value << 256;
  out << YAML::Key << "overflow" << YAML::Value << "block";
  out << YAML::Key << "wait_for_client_s" << YAML::Value << args.wait_for_client_s;
  out << YAML::EndMap << YAML::EndMap;
  return out.c_str();
}

/// Runs the graph once to its end (or a signal); false when it cannot start.
bool PlayOnce(const std::string& text, const ViewArgs& args,
              const std::shared_ptr<view::FoxgloveServer>& server) {
  std::unique_ptr<Graph> graph;
  try {
    graph = Graph::FromText(text, args.log, BuiltinCatalog());
  } catch (const GraphError& e) {
    for (const Diagnostic& d : e.diagnostics()) std::cerr << d.ToString() << "\n";
    return false;
  }
  Executor executor(*graph, RunOptions{});
  for (View* view : ViewStages(*graph)) view->UseServer(server);
  try {
    executor.Start();
  } catch (const ConfigError& e) {
    std::cerr << "vtpipe view: " << e.what() << "\n";
    return false;
  }
  while (!executor.finished()) {
    if (g_view_stop != 0) executor.RequestStop();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  executor.Join();
  if (const std::optional<StageFailure> failure = executor.failure()) {
    std::cerr << "vtpipe view: stage '" << failure->stage << "' failed: " << failure->message
              << "\n";
    return false;
  }
  return true;
}

int ViewLog(const ViewArgs& args) {
  std::signal(SIGINT, OnViewStop);
  std::signal(SIGTERM, OnViewStop);
  std::vector<std::pair<std::string, std::string>> streams;
  try {
    const auto reader = record::LogReader::Open(args.log);
    for (const record::ChannelInfo& c : reader->header().channels) {
      const io::WireType* type = io::FindWireTypeByWireName(c.type);
      if (type == nullptr) {
        std::cerr << "vtpipe view: note: stream " << c.stream << " (" << c.type
                  << ") has no in-process type here; not served\n";
        continue;
      }
      streams.emplace_back(c.stream, std::string(type->type_name()));
    }
  } catch (const record::LogError& e) {
    std::cerr << "vtpipe view: " << e.what() << "\n";
    return kExitBadConfig;
  }
  if (streams.empty()) {
    std::cerr << "vtpipe view: " << args.log << " records no stream this build can serve\n";
    return kExitBadConfig;
  }
  view::ServerOptions options;
  try {
    view::ParseListenAddress(args.listen, options.address, options.port);
  } catch (const std::invalid_argument& e) {
    std::cerr << "vtpipe view: --listen: " << e.what() << "\n";
    return kExitBadConfig;
  }
  options.metadata = {{"log", args.log}, {"clock", "replay"}};
  options.files = view::BuiltinWebFiles();
  auto server = std::make_shared<view::FoxgloveServer>(std::move(options));
  try {
    server->Start();
  } catch (const std::runtime_error& e) {
    std::cerr << "vtpipe view: " << e.what() << "\n";
    return kExitBadConfig;
  }
  std::cerr << "vtpipe: " << LiveViewNote(server->url()) << std::endl;
  const std::string text = ReplayGraph(args, streams);
  bool ok = true;
  do {
    ok = PlayOnce(text, args, server);
  } while (ok && args.loop && g_view_stop == 0);
  View::DrainClients(*server, 2.0);
  server->Stop();
  return ok ? kExitOk : kExitBadConfig;
}

}  // namespace

void RegisterViewCommand(CLI::App& app, CommandList& commands) {
  auto args = std::make_shared<ViewArgs>();
  CLI::App* view = app.add_subcommand(
      "view",
      "serve a .vtlog recording through the live view (Foxglove WebSocket and the page at\n"
      "http://ADDR:PORT/), paced by its timestamps (docs/view.md)");
  view->add_option("log", args->log, "the .vtlog file")->required();
  view->add_option("--listen", args->listen, "[ADDR:]PORT to serve on (default 127.0.0.1:8765)");
  view->add_option("--speed", args->speed, "playback rate relative to the recording; 0: flat out")
      ->check(CLI::NonNegativeNumber);
  view->add_flag("--loop", args->loop, "start again at the end, keeping the clients");
  view->add_option("--wait-for-client", args->wait_for_client_s,
                   "before playing, wait up to S seconds for a client subscribed to every "
                   "channel (each loop)")
      ->check(CLI::Range(0.0, 3600.0));
  commands.emplace_back(view, [args] { return ViewLog(*args); });
}

}  // namespace vtp::cli
