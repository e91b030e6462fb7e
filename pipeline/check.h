#pragma once
/// @file
/// Always-on checks for programmer errors: they abort with file and line, in every build.

#include <cstdio>
#include <cstdlib>

namespace vtp::internal {
[[noreturn]] inline void CheckFailed(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "vtpipe: internal check failed: %s at %s:%d\n", condition, file, line);
  std::abort();
}
}  // namespace vtp::internal

/// Aborts with the condition, file and line when `condition` is false.
#define VTP_CHECK(condition)                                                        \
  do {                                                                              \
    if (!(condition)) ::vtp::internal::CheckFailed(#condition, __FILE__, __LINE__); \
  } while (false)
