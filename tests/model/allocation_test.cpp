// "No allocation per step after warm-up": every malloc and operator new of the
// process is counted (the test links with -Wl,--wrap=malloc, which also catches
// Eigen's aligned allocations inside mapfw_model) while the engine runs passes
// of a batch size it has seen before.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>

#include "mapfw/model/engine.hpp"

namespace {
std::atomic<long> allocations{0};
std::atomic<bool> counting{false};
}  // namespace

extern "C" void* __real_malloc(size_t size);
extern "C" void* __wrap_malloc(size_t size) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
  return __real_malloc(size);
}

void* operator new(size_t size) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = __real_malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }

using namespace mapfw::model;

class EngineAllocation : public ::testing::TestWithParam<Precision> {};

// In every precision (bf16 and int8 pack the attention's keys and values per head
// into scratch sized at construction).
TEST_P(EngineAllocation, NoHeapAllocationPerPassAfterWarmUp) {
  auto w = std::make_shared<const Weights>(random_weights(ModelConfig::small(), 2));
  Engine engine(w, {.threads = 2, .precision = GetParam()});
  const int batch = 9;  // an odd batch: the two threads run unequal shares
  std::vector<uint8_t> tokens(batch * 256);
  for (size_t i = 0; i < tokens.size(); ++i) tokens[i] = static_cast<uint8_t>(i % 67);
  std::vector<float> sre(tokens.size() * 3, 0.25f), actions(batch * 5), world(tokens.size() * 67);
  engine.fast(tokens, actions);
  engine.hybrid(tokens, sre, actions, world);
  // The counters work: operator new and a plain malloc are both seen.
  counting = true;
  { std::vector<int> probe(100); }
  void* volatile raw = std::malloc(64);  // volatile: the call cannot be optimised away
  counting = false;
  std::free(raw);
  ASSERT_GE(allocations.load(), 2);
  allocations = 0;
  counting = true;
  for (int step = 0; step < 2; ++step) {
    engine.fast(tokens, actions);
    engine.hybrid(tokens, sre, actions, world);
  }
  counting = false;
  EXPECT_EQ(allocations.load(), 0);
}

INSTANTIATE_TEST_SUITE_P(Precisions, EngineAllocation, ::testing::Values(Precision::Fp32, Precision::Bf16, Precision::Int8),
                         [](const auto& info) { return std::string(precision_name(info.param)); });
