#pragma once
/// @file
/// Runs a program as a child process the way a user would (fork + exec, no shell), with
/// an optional working directory, extra environment and file size limit, and collects
/// its exit status, stdout and stderr. Between fork and exec the child only makes
/// system calls, so the caller may have threads.

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace vtp::testing {

struct ChildOptions {
  std::string cwd;                 ///< "" keeps the test's
  std::vector<std::string> env;    ///< "NAME=value" added to the test's environment
  long long file_size_limit = -1;  ///< RLIMIT_FSIZE in bytes (SIGXFSZ ignored); -1: none
  std::string stdout_path;         ///< where stdout goes; "" a temp file read back
  std::string stderr_path;         ///< likewise
};

struct ChildResult {
  int exit_code = -1;  ///< -1 when killed by a signal
  std::string out;
  std::string err;
};

inline std::string SlurpFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Starts `argv` (argv[0] a path) and returns its pid; -1 when fork fails.
inline pid_t SpawnChild(const std::vector<std::string>& argv, const ChildOptions& options) {
  std::vector<std::string> env_strings = options.env;
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::vector<char*> env;
  for (char** e = environ; *e != nullptr; ++e) env.push_back(*e);
  for (std::string& e : env_strings) env.push_back(e.data());
  env.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid != 0) return pid;
  // The child: system calls only, then exec.
  if (!options.cwd.empty() && ::chdir(options.cwd.c_str()) != 0) ::_exit(126);
  const auto redirect = [](const std::string& path, int fd) {
    if (path.empty()) return;
    const int f = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (f < 0 || ::dup2(f, fd) < 0) ::_exit(126);
    ::close(f);
  };
  redirect(options.stdout_path, STDOUT_FILENO);
  redirect(options.stderr_path, STDERR_FILENO);
  if (options.file_size_limit >= 0) {
    ::signal(SIGXFSZ, SIG_IGN);  // write(2) then fails with EFBIG instead of a kill
    const rlimit limit{static_cast<rlim_t>(options.file_size_limit),
                       static_cast<rlim_t>(options.file_size_limit)};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(126);
  }
  ::execve(args[0], args.data(), env.data());
  ::_exit(127);
}

/// Exit code of `pid` once it ends (-1 if a signal ended it).
inline int WaitForChild(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Runs `argv` to its end; stdout and stderr go to `scratch_prefix`.out / .err.
inline ChildResult RunChild(const std::vector<std::string>& argv, const std::string& scratch_prefix,
                            ChildOptions options = {}) {
  if (options.stdout_path.empty()) options.stdout_path = scratch_prefix + ".out";
  if (options.stderr_path.empty()) options.stderr_path = scratch_prefix + ".err";
  ChildResult r;
  const pid_t pid = SpawnChild(argv, options);
  if (pid < 0) return r;
  r.exit_code = WaitForChild(pid);
  r.out = SlurpFile(options.stdout_path);
  r.err = SlurpFile(options.stderr_path);
  return r;
}

}  // namespace vtp::testing
