#pragma once
// "No allocation larger than the input justifies", tested without risking the
// machine: while an AllocationCap is alive, any operator new asking for more
// than the cap throws std::bad_alloc instead of allocating, and the largest
// request is recorded. A parser that sizes a buffer from a hostile header then
// fails with bad_alloc (the test sees it) rather than taking gigabytes.
// Link tests/allocation_cap.cpp into the test binary (it replaces operator new).
#include <cstddef>

namespace mapfw::test {

class AllocationCap {
 public:
  explicit AllocationCap(size_t max_bytes);
  ~AllocationCap();
  AllocationCap(const AllocationCap&) = delete;
  AllocationCap& operator=(const AllocationCap&) = delete;
  size_t largest_request() const;  // bytes, refused requests included
};

}  // namespace mapfw::test
