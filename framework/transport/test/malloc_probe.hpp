#pragma once
/// @file
/// Counts the C heap calls (malloc, calloc, realloc, free, ...) a thread makes inside a scope,
/// including those made in Cyclone DDS (which allocates with malloc, not operator new). The
/// counting replacements are in malloc_probe.cpp, linked into the test executable only; under a
/// sanitizer (which replaces malloc itself) they are left out and Supported() is false.

#include <cstdint>

namespace rsoi::framework::testing {

struct HeapCalls {
  std::uint64_t allocations = 0;  ///< malloc, calloc, realloc, aligned allocations
  std::uint64_t frees = 0;        ///< free (of a non-null pointer)
};

/// Counts this thread's heap calls from construction to calls().
class MallocProbe {
 public:
  MallocProbe();
  ~MallocProbe();
  MallocProbe(const MallocProbe&) = delete;
  MallocProbe& operator=(const MallocProbe&) = delete;
  HeapCalls calls() const;
  static bool Supported();
};

}  // namespace rsoi::framework::testing
