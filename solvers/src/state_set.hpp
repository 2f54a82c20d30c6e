#pragma once
// A set of 64-bit keys for the inner loops of the space-time searches: open
// addressing with linear probing, cleared in O(1) by a generation stamp, so a
// search that runs thousands of times per second neither allocates nor sweeps.
// (std::unordered_set allocated one node per insert: 40 % of an LNS round.)
#include <algorithm>
#include <cstdint>
#include <vector>

namespace mapfw::lns {

class StateSet {
 public:
  StateSet() { resize(1 << 12); }
  void clear() {
    size_ = 0;
    if (++generation_ == 0) {  // wrapped: forget every old stamp once
      std::fill(stamp_.begin(), stamp_.end(), 0);
      generation_ = 1;
    }
  }
  bool contains(uint64_t key) const {
    for (size_t s = slot(key);; s = (s + 1) & mask_) {
      if (stamp_[s] != generation_) return false;
      if (keys_[s] == key) return true;
    }
  }
  // Inserts; false if the key was present.
  bool insert(uint64_t key) {
    if (2 * (size_ + 1) > keys_.size()) grow();
    size_t s = slot(key);
    for (; stamp_[s] == generation_; s = (s + 1) & mask_) {
      if (keys_[s] == key) return false;
    }
    stamp_[s] = generation_;
    keys_[s] = key;
    ++size_;
    return true;
  }

 private:
  size_t slot(uint64_t key) const { return static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> 20) & mask_; }
  void resize(size_t capacity) {
    keys_.assign(capacity, 0);
    stamp_.assign(capacity, 0);
    mask_ = capacity - 1;
    generation_ = 1;
    size_ = 0;
  }
  void grow() {
    std::vector<uint64_t> old;
    for (size_t s = 0; s < keys_.size(); ++s) {
      if (stamp_[s] == generation_) old.push_back(keys_[s]);
    }
    resize(keys_.size() * 2);
    for (uint64_t k : old) insert(k);
  }
  std::vector<uint64_t> keys_;
  std::vector<uint32_t> stamp_;
  size_t mask_ = 0, size_ = 0;
  uint32_t generation_ = 1;
};

}  // namespace mapfw::lns
