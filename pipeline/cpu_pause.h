#pragma once
/// @file
/// The spin-wait hint: tells the core this is a busy-wait loop (x86 `pause`).

#include <thread>

namespace vtp {

inline void CpuPause() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}

}  // namespace vtp
