#pragma once
/// @file
/// The `vtpipe` subcommands. Exit codes: 0 success (also after SIGINT/SIGTERM), 1 a
/// stage failed at run time, 2 a bad graph, parameter or command line.

#include <string>
#include <vector>

namespace vtp::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitStageFailed = 1;
inline constexpr int kExitBadConfig = 2;

struct RunArgs {
  std::string graph;
  double duration_s = 0;
  long long frames = 0;
  std::vector<std::string> overrides;
  std::string stats_json;
  bool free_run = false;
  double refresh_s = 1.0;
};

int Run(const RunArgs& args);
int Validate(const std::string& graph, const std::vector<std::string>& overrides);
int Stages(bool json);

}  // namespace vtp::cli
