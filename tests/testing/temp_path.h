#pragma once
/// @file
/// A scratch file path private to the running test: ctest runs test cases in parallel
/// processes, so a fixed name in the temp folder would be shared between them.

#include <gtest/gtest.h>
#include <unistd.h>

#include <string>

namespace vtp::testing {

/// TempDir()/<pid>_<suite>_<test>_<name>.
inline std::string TempPath(const std::string& name) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string test = info ? std::string(info->test_suite_name()) + "_" + info->name() : "";
  for (char& c : test) {
    if (c == '/') c = '_';
  }
  return ::testing::TempDir() + std::to_string(getpid()) + "_" + test + "_" + name;
}

}  // namespace vtp::testing
