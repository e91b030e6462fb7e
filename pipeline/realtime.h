#pragma once
/// @file
/// Real-time rights of the process, for the groups' `priority` and `lock_memory`
/// (docs/runtime.md#real-time-groups). Each returns "" on success, else the reason, worded
/// for the user (which right is missing and what the limit is now).

#include <string>

namespace vtp {

/// Whether a thread of this process may run SCHED_FIFO at `priority` (1..99): tried on
/// the calling thread and reverted at once, so it covers capabilities, RLIMIT_RTPRIO and
/// a cgroup without real-time time alike.
std::string FifoRefusal(int priority);

/// Runs the calling thread SCHED_FIFO at `priority`.
std::string RunCallingThreadFifo(int priority);

/// mlockall(MCL_CURRENT | MCL_FUTURE): the whole process, now and later.
std::string LockAllMemory();

}  // namespace vtp
