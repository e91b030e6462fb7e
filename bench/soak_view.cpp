#include "bench/soak_view.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "stages/view/view.h"

namespace vtp::bench {
namespace {

View* FindView(const Graph& graph) { return dynamic_cast<View*>(graph.FindStage("view")); }

}  // namespace

std::string SoakViewSection() {
  return "view:\n  listen: \"127.0.0.1:0\"\n  streams: [left_contacts.contacts, "
         "right_contacts.contacts, left_servo.twist, right_servo.twist, left_calib.frames]\n";
}

SoakViewClient::SoakViewClient(Graph& graph, std::string drain_client, std::string output_path)
    : graph_(graph), drain_client_(std::move(drain_client)), output_path_(std::move(output_path)) {
  View* view = FindView(graph_);
  if (view == nullptr) throw std::runtime_error("soak: the graph has no View stage 'view'");
  view->SetOnListening([this](const std::string& url) {
    std::lock_guard lock(mutex_);
    url_ = url;
  });
}

SoakViewClient::~SoakViewClient() {
  if (pid_ > 0) {
    ::kill(pid_, SIGTERM);
    ::waitpid(pid_, nullptr, 0);
  }
}

bool SoakViewClient::Launch(double seconds) {
  std::string url;
  for (int i = 0; i < 1000 && url.empty(); ++i) {
    {
      std::lock_guard lock(mutex_);
      url = url_;
    }
    if (url.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (url.empty()) {
    std::printf("soak: the live view never listened\n");
    return false;
  }
  const std::string duration = std::to_string(seconds + 30);
  std::vector<std::string> args = {drain_client_, "--url",         url, "--duration-s",
                                   duration,      "--idle-stop-s", "5"};
  pid_ = ::fork();
  if (pid_ < 0) return false;
  if (pid_ == 0) {
    const int out = ::open(output_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (out >= 0) ::dup2(out, STDOUT_FILENO);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::perror("soak: exec ws_drain_client");
    ::_exit(127);
  }
  std::printf("soak: live view at %s, client %s (pid %d)\n", url.c_str(), drain_client_.c_str(),
              static_cast<int>(pid_));
  return true;
}

bool SoakViewClient::Finish(const Graph& graph) {
  int status = 0;
  const pid_t pid = pid_;
  pid_ = -1;
  if (pid <= 0 || ::waitpid(pid, &status, 0) != pid) return false;
  std::ifstream in(output_path_);
  std::string line;
  std::getline(in, line);
  const nlohmann::json report = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  std::uint64_t edge_drops = 0;
  for (const auto& e : graph.edges()) {
    if (e->name().find("->view.") == std::string::npos) continue;
    edge_drops += e->metrics().dropped_oldest.Get() + e->metrics().dropped_newest.Get();
  }
  std::string counters;
  if (const View* view = FindView(graph)) {
    for (const auto& [name, value] : view->ExtraCounters()) {
      counters += " " + std::string(name) + " " + std::to_string(value);
    }
  }
  const bool ok = report.is_object() && report.value("messages", 0ull) > 0;
  std::printf("soak: view client: %s; exit %d\n", ok ? line.c_str() : "no report",
              WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  std::printf("soak: view:%s; drops on the view's input edges %llu\n", counters.c_str(),
              static_cast<unsigned long long>(edge_drops));
  return ok;
}

}  // namespace vtp::bench
