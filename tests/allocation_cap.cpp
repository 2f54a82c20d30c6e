// Replacement operator new / delete for AllocationCap (see allocation_cap.hpp).
#include "allocation_cap.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<size_t> cap{0};  // 0: no cap
std::atomic<size_t> largest{0};

void* allocate(size_t size) {
  const size_t limit = cap.load(std::memory_order_relaxed);
  if (limit != 0) {
    size_t seen = largest.load(std::memory_order_relaxed);
    while (size > seen && !largest.compare_exchange_weak(seen, size, std::memory_order_relaxed)) {
    }
    if (size > limit) throw std::bad_alloc();
  }
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(size_t size) { return allocate(size); }
void* operator new[](size_t size) { return allocate(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }
// The nothrow forms too (std::stable_sort's temporary buffer uses them): every form of new
// that can meet one of the deletes above must come from this file, or a sanitizer sees its
// own operator new freed with free().
void* operator new(size_t size, const std::nothrow_t&) noexcept {
  try {
    return allocate(size);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void* operator new[](size_t size, const std::nothrow_t& tag) noexcept { return operator new(size, tag); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace mapfw::test {

AllocationCap::AllocationCap(size_t max_bytes) {
  largest.store(0);
  cap.store(max_bytes);
}
AllocationCap::~AllocationCap() { cap.store(0); }
size_t AllocationCap::largest_request() const { return largest.load(); }

}  // namespace mapfw::test
