#pragma once
/// @file
/// What a SIGKILLed Fast DDS process leaves in /dev/shm, removed after a test that
/// kills publishers (dds_restart_test), so repeated runs do not fill the machine's
/// shared memory (~0.5 MB a killed process).
///
/// A segment `fastrtps_<hex>` is owned by the process that holds an flock on its
/// `fastrtps_<hex>_el` file (Fast DDS's RobustExclusiveLock); one whose lock can be
/// taken has no live owner. Port files (`fastrtps_port<N>`, `_el`, `_sl`, `sem.…_mutex`) are
/// removed for the ports of `domain` only: 7400 + 250·domain + [0, 250), the test
/// process's own domain, once it has no participant left.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <set>
#include <string>

namespace vtp::dds::testing {

inline std::set<std::string> ShmEntries() {
  std::set<std::string> out;
  std::error_code error;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm", error)) {
    out.insert(e.path().filename().string());
  }
  return out;
}

inline bool OwnerIsGone(const std::string& lock_file) {
  const int fd = ::open(lock_file.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return false;
  const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  ::close(fd);  // releases the lock
  return free;
}

/// Removes the ownerless segments that appeared since `before`, and `domain`'s port files.
inline void RemoveShmLeftovers(const std::set<std::string>& before, int domain) {
  const std::string dir = "/dev/shm/";
  const int first_port = 7400 + 250 * domain;
  for (const std::string& name : ShmEntries()) {
    if (before.count(name) != 0) continue;
    const std::string segment_prefix = "fastrtps_";
    if (name.rfind(segment_prefix, 0) == 0 && name.find("port") == std::string::npos &&
        name.size() > 3 && name.compare(name.size() - 3, 3, "_el") == 0) {
      if (OwnerIsGone(dir + name)) {
        ::unlink((dir + name.substr(0, name.size() - 3)).c_str());
        ::unlink((dir + name).c_str());
      }
    }
  }
  for (int port = first_port; port < first_port + 250; ++port) {
    const std::string p = "fastrtps_port" + std::to_string(port);
    for (const std::string& name : {p, p + "_el", p + "_sl", "sem." + p + "_mutex"}) {
      ::unlink((dir + name).c_str());
    }
  }
}

}  // namespace vtp::dds::testing
