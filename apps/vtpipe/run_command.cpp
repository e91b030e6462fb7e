// `vtpipe run` and `vtpipe validate`.
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "apps/vtpipe/commands.h"
#include "apps/vtpipe/live_view.h"
#include "pipeline/executor.h"
#include "pipeline/stats_report.h"
#include "stages/builtin_catalog.h"

namespace vtp::cli {

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void OnStopSignal(int signal) { g_stop_signal = signal; }

std::unique_ptr<Graph> LoadOrReport(const std::string& path, std::vector<std::string> overrides,
                                    const std::string& view = "") {
  try {
    std::ifstream in(path);
    if (!in || view.empty()) return Graph::Load(path, BuiltinCatalog(), overrides);
    std::stringstream text;
    text << in.rdbuf();
    return Graph::FromText(WithLiveView(text.str(), view, overrides), path, BuiltinCatalog(),
                           overrides);
  } catch (const GraphError& e) {
    for (const Diagnostic& d : e.diagnostics()) std::cerr << d.ToString() << "\n";
    std::cerr << e.diagnostics().size() << (e.diagnostics().size() == 1 ? " problem" : " problems")
              << " in " << path << "\n";
    return nullptr;
  }
}

int CountLines(const std::string& text) {
  int n = 0;
  for (char c : text) n += c == '\n';
  return n;
}

}  // namespace

int Validate(const std::string& graph, const std::vector<std::string>& overrides) {
  std::unique_ptr<Graph> g = LoadOrReport(graph, overrides);
  if (!g) return kExitBadConfig;
  std::cout << graph << ": ok (" << g->stages().size() << " stages, " << g->edges().size()
            << " edges, " << g->groups().size() << " groups, clock "
            << ClockModeName(g->clock_mode()) << ")\n";
  return kExitOk;
}

int Run(const RunArgs& args) {
  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
  std::unique_ptr<Graph> graph = LoadOrReport(args.graph, args.overrides, args.view);
  if (!graph) return kExitBadConfig;
  RunOptions options;
  options.duration_s = args.duration_s;
  options.max_frames = args.frames;
  options.free_run = args.free_run;
  options.no_rt = args.no_rt;
  Executor executor(*graph, options);
  ConnectViews(*graph, executor);
  try {
    executor.Start();
  } catch (const ConfigError& e) {
    std::cerr << args.graph << ": " << e.what() << "\n";
    return kExitBadConfig;
  }
  for (const std::string& note : executor.notes()) std::cerr << "vtpipe: note: " << note << "\n";

  const bool tty = isatty(STDOUT_FILENO) != 0;
  StatsReporter reporter(*graph);
  int lines_shown = 0;
  auto show = [&](std::int64_t elapsed_ns) {
    const std::string table = reporter.Table(elapsed_ns);
    if (tty && lines_shown > 0) std::printf("\x1b[%dF\x1b[J", lines_shown);
    std::printf("%s [%s] t=%.1fs\n%s", graph->name().c_str(),
                std::string(ClockModeName(graph->clock_mode())).c_str(),
                static_cast<double>(elapsed_ns) / 1e9, table.c_str());
    if (!tty) std::printf("\n");
    std::fflush(stdout);
    lines_shown = tty ? CountLines(table) + 1 : 0;
  };
  const auto refresh = std::chrono::duration<double>(args.refresh_s);
  auto next_show = std::chrono::steady_clock::now() + refresh;
  bool stop_requested = false;
  while (!executor.finished()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (g_stop_signal != 0 && !stop_requested) {
      executor.RequestStop();
      stop_requested = true;
    }
    if (std::chrono::steady_clock::now() >= next_show) {
      show(executor.ElapsedNs());
      next_show += refresh;
    }
  }
  executor.Join();
  const std::int64_t elapsed = executor.ElapsedNs();
  reporter = StatsReporter(*graph);  // the final table: rates over the whole run
  show(elapsed);
  const std::optional<StageFailure> failure = executor.failure();
  bool stats_written = true;
  if (!args.stats_json.empty()) {
    std::ofstream out(args.stats_json);
    out << reporter.Json(elapsed, failure ? failure->stage : "", failure ? failure->message : "");
    stats_written = static_cast<bool>(out);
    if (!stats_written)
      std::cerr << "vtpipe: cannot write --stats-json " << args.stats_json << "\n";
  }
  if (failure) {
    std::cerr << "vtpipe: stage '" << failure->stage << "' failed: " << failure->message << "\n";
    return kExitStageFailed;
  }
  if (g_stop_signal != 0) std::cerr << "vtpipe: stopped by signal " << g_stop_signal << "\n";
  return stats_written ? kExitOk : kExitBadConfig;
}

}  // namespace vtp::cli
