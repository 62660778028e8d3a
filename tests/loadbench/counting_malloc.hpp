// SPDX-License-Identifier: MIT
// Counts the heap allocations of the calling thread: malloc and its family are interposed (glibc allows
// it, forwarding to its __libc_* entry points), so allocations through operator new, through C code in
// Fast DDS and through the C library all count. Per thread, so that Fast DDS's own background threads
// (discovery, events) do not show up in the count of the thread under test. Include it in exactly one
// translation unit of an executable.
#pragma once

#include <cerrno>
#include <cstddef>

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* p);
}

namespace mocap::test {
/// Allocations made by this thread so far (constant-initialised TLS: reading it never allocates).
inline thread_local long t_allocations = 0;
}  // namespace mocap::test

extern "C" {
void* malloc(std::size_t size) noexcept {
  ++mocap::test::t_allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  ++mocap::test::t_allocations;
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  ++mocap::test::t_allocations;
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  ++mocap::test::t_allocations;
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept { return memalign(alignment, size); }
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  *out = memalign(alignment, size);
  return *out != nullptr ? 0 : ENOMEM;
}
void free(void* p) noexcept { __libc_free(p); }
}

namespace mocap::test {

/// Allocations this thread makes while `body` runs.
template <class Body>
long allocations_in(Body&& body) {
  const long before = t_allocations;
  body();
  return t_allocations - before;
}

}  // namespace mocap::test
