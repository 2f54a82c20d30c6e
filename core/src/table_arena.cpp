#include "table_arena.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <new>

namespace mapfw {

namespace {
constexpr size_t kHugePage = size_t{2} << 20;
constexpr size_t kFirstChunk = size_t{64} << 10;
constexpr size_t kLargestChunk = size_t{64} << 20;
constexpr size_t kAlign = 64;

size_t round_up(size_t n, size_t to) { return (n + to - 1) / to * to; }
}  // namespace

TableArena::~TableArena() {
  for (const Chunk& c : chunks_) munmap(c.base, c.size);
}

void TableArena::add_chunk(size_t at_least) {
  // Chunks double with what is reserved so far: few chunks for 10,000 tables,
  // one small chunk for a training map.
  size_t size = std::max({at_least, kFirstChunk, std::min(reserved_, kLargestChunk)});
  const bool huge = size >= 2 * kHugePage;
  size = round_up(size, huge ? kHugePage : size_t{4096});
  // Anonymous mappings come zeroed; a huge-page chunk is over-mapped by one
  // huge page and trimmed to a 2 MiB-aligned range.
  const size_t mapped = huge ? size + kHugePage : size;
  void* p = mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  char* base = static_cast<char*>(p);
  if (huge) {
    char* aligned = reinterpret_cast<char*>(round_up(reinterpret_cast<uintptr_t>(base), kHugePage));
    if (aligned > base) munmap(base, static_cast<size_t>(aligned - base));
    const size_t tail = static_cast<size_t>(base + mapped - (aligned + size));
    if (tail > 0) munmap(aligned + size, tail);
    base = aligned;
#ifdef MADV_HUGEPAGE
    madvise(base, size, MADV_HUGEPAGE);  // a hint: without THP the chunk still works, page by page
#endif
  }
  chunks_.push_back({base, size});
  next_ = base;
  left_ = size;
  reserved_ += size;
}

void* TableArena::allocate(size_t bytes) {
  bytes = round_up(std::max<size_t>(bytes, 1), kAlign);
  if (bytes > left_) add_chunk(bytes);
  void* p = next_;
  next_ += bytes;
  left_ -= bytes;
  return p;
}

}  // namespace mapfw
