#pragma once
// Zeroed memory for the distance tables of one cache, freed all together with
// the cache. One calloc per table (the previous scheme) made every first write
// to a fresh 4 KiB page a page fault: 20-25 % of a 10,000-agent first solution.
// Here tables are slices of big chunks; chunks of 4 MiB and more are
// 2 MiB-aligned and advised for transparent huge pages, so the kernel maps
// and zeroes them 2 MiB at a time. Small maps (the training distribution) stay
// on small, ordinary chunks. Not thread-safe: the cache calls it under its lock.
#include <cstddef>
#include <vector>

namespace mapfw {

class TableArena {
 public:
  TableArena() = default;
  TableArena(const TableArena&) = delete;
  TableArena& operator=(const TableArena&) = delete;
  ~TableArena();
  // `bytes` of zeroed memory, 64-byte aligned, valid until the arena is destroyed.
  void* allocate(size_t bytes);
  size_t reserved_bytes() const { return reserved_; }

 private:
  struct Chunk {
    void* base;
    size_t size;
  };
  void add_chunk(size_t at_least);
  std::vector<Chunk> chunks_;
  char* next_ = nullptr;
  size_t left_ = 0;
  size_t reserved_ = 0;
};

}  // namespace mapfw
