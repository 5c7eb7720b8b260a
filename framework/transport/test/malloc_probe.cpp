// glibc's allocator under counting wrappers: the executable's malloc & co. interpose the C
// library's for every shared library (Cyclone DDS included); the real ones are glibc's
// __libc_* entry points. Counting is per thread and only inside a MallocProbe.
#include "malloc_probe.hpp"

#include <cstddef>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define RSOI_MALLOC_PROBE 0
#else
#define RSOI_MALLOC_PROBE 1
#endif

namespace rsoi::framework::testing {
namespace {
thread_local bool t_counting = false;
thread_local HeapCalls t_calls;
}  // namespace

MallocProbe::MallocProbe() {
  t_calls = {};
  t_counting = true;
}
MallocProbe::~MallocProbe() { t_counting = false; }
HeapCalls MallocProbe::calls() const { return t_calls; }
bool MallocProbe::Supported() { return RSOI_MALLOC_PROBE != 0; }

}  // namespace rsoi::framework::testing

#if RSOI_MALLOC_PROBE
using rsoi::framework::testing::t_calls;
using rsoi::framework::testing::t_counting;

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  if (t_counting) ++t_calls.allocations;
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  if (t_counting) ++t_calls.allocations;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  if (t_counting) ++t_calls.allocations;
  return __libc_realloc(p, n);
}
void* memalign(std::size_t align, std::size_t n) {
  if (t_counting) ++t_calls.allocations;
  return __libc_memalign(align, n);
}
void* aligned_alloc(std::size_t align, std::size_t n) { return memalign(align, n); }
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  *out = memalign(align, n);
  return *out == nullptr ? 12 /* ENOMEM */ : 0;
}
void free(void* p) {
  if (t_counting && p != nullptr) ++t_calls.frees;
  __libc_free(p);
}
}
#endif
