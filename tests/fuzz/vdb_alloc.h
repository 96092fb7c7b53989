// Included by the vdb and nvdb fuzz targets only. OpenVDB 10.0.1 allocates with new[] the size a
// compressed chunk declares before reading it (io::bloscFromStream): a corrupt size asks for
// terabytes. The Release build gets std::bad_alloc (exit 2, tested); ASan's own operator new
// reports such a request as a fatal error whatever allocator_may_return_null says. These
// replacements (exported to libopenvdb, which calls them) allocate through malloc, which ASan
// still checks and which returns null under allocator_may_return_null=1 (scripts/fuzz.sh sets it
// for these targets), and throw std::bad_alloc as the standard says, so the harness sees what
// the Release build does.
#pragma once
#include <cstdlib>
#include <new>

void* operator new(std::size_t n) {
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
