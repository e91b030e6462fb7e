#include "pipeline/realtime.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <cerrno>
#include <cstring>
#include <fstream>

namespace vtp {

namespace {

constexpr int kCapIpcLock = 14;  // linux/capability.h
constexpr int kCapSysNice = 23;

/// Whether the calling thread has capability `bit` in its effective set.
bool HasCapability(int bit) {
  std::ifstream status("/proc/thread-self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("CapEff:", 0) == 0) return (std::stoull(line.substr(7), nullptr, 16) >> bit) & 1;
  }
  return false;
}

rlim_t SoftLimit(int resource) {
  rlimit limit{};
  return getrlimit(resource, &limit) == 0 ? limit.rlim_cur : 0;
}

std::string LimitText(rlim_t value, rlim_t unit = 1) {
  return value == RLIM_INFINITY ? "unlimited" : std::to_string(value / unit);
}

std::string FifoReason(int priority, int err) {
  const rlim_t limit = SoftLimit(RLIMIT_RTPRIO);
  const std::string p = std::to_string(priority);
  if (HasCapability(kCapSysNice) || limit == RLIM_INFINITY ||
      limit >= static_cast<rlim_t>(priority)) {
    return "priority " + p + " was refused (" + std::strerror(err) +
           ") although permitted: the kernel gives this cgroup no real-time time "
           "(cpu.rt_runtime_us / sched_rt_runtime_us)";
  }
  return "priority " + p + " needs CAP_SYS_NICE or an RLIMIT_RTPRIO of at least " + p + " (now " +
         LimitText(limit) + ")";
}

}  // namespace

std::string FifoRefusal(int priority) {
  int policy = 0;
  sched_param saved{};
  pthread_getschedparam(pthread_self(), &policy, &saved);
  sched_param want{};
  want.sched_priority = priority;
  const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &want);
  if (err != 0) return FifoReason(priority, err);
  pthread_setschedparam(pthread_self(), policy, &saved);
  return "";
}

std::string RunCallingThreadFifo(int priority) {
  sched_param want{};
  want.sched_priority = priority;
  const int err = pthread_setschedparam(pthread_self(), SCHED_FIFO, &want);
  return err == 0 ? "" : FifoReason(priority, err);
}

std::string LockAllMemory() {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) return "";
  const int err = errno;
  if (HasCapability(kCapIpcLock)) {
    return std::string("lock_memory: mlockall failed (") + std::strerror(err) +
           ") with CAP_IPC_LOCK";
  }
  return "lock_memory needs CAP_IPC_LOCK or an RLIMIT_MEMLOCK above the process's size (now " +
         LimitText(SoftLimit(RLIMIT_MEMLOCK), 1024) + " KiB; mlockall: " + std::strerror(err) + ")";
}

}  // namespace vtp
