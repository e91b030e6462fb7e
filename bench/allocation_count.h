#pragma once
/// @file
/// Allocations (global operator new calls) of this process so far, for benchmarks that
/// link allocation_count.cpp.

#include <cstdint>

std::uint64_t AllocationCount();
