#pragma once
/// @file
/// Shared by the DDS tests: a domain and topic names of their own per test process (tests
/// run in parallel), polling with a generous timeout (a loaded 2-core machine discovers
/// slowly; nothing here asserts time), and the ASan option Fast DDS 2.9 needs.

#include <unistd.h>

#include <chrono>
#include <functional>
#include <string>
#include <thread>

#if defined(__SANITIZE_ADDRESS__)
// Fast DDS 2.9 deletes its statistics writer through the wrong type (a library bug, seen
// in ~RTPSWriter); without this every DDS test aborts under VTP_SANITIZE=address. Not
// inline, so that it is emitted: include this header from one file per test binary.
extern "C" __attribute__((used)) const char* __asan_default_options() {
  return "new_delete_type_mismatch=0";
}
#endif

namespace vtp::dds::testing {

/// Generous: discovery on a loaded machine can take seconds.
inline constexpr std::chrono::milliseconds kDiscoveryTimeout{15000};

/// A DDS domain of this test process's own, so parallel test processes never meet.
/// (A forked child passes its parent's pid to meet it.)
inline int TestDomain(int pid = ::getpid()) { return 1 + pid % 230; }

inline std::string UniqueTopic(const std::string& name) {
  return "vtp_test/" + std::to_string(::getpid()) + "/" + name;
}

/// Polls `done` until it holds or `timeout` passes; the last check decides.
inline bool WaitUntil(const std::function<bool()>& done,
                      std::chrono::milliseconds timeout = kDiscoveryTimeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return done();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace vtp::dds::testing
