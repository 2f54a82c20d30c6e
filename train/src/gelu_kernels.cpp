// The MLP's GELU and its gradient on bf16 tensors (gelu_kernels.hpp).
#include "gelu_kernels.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <unsupported/Eigen/SpecialFunctions>

#include "softmax_kernels.hpp"

namespace mapfw::train::kernels {

namespace {

constexpr int64_t kChunk = 1024;  // floats per pass: three buffers stay in L1
constexpr float kInvSqrt2 = 0.70710678118654752f;
constexpr float kInvSqrt2Pi = 0.39894228040143268f;

using Chunk = Eigen::Map<Eigen::ArrayXf>;

}  // namespace

void gelu_forward(const uint16_t* x, uint16_t* y, int64_t begin, int64_t end) {
  alignas(64) float in[kChunk], out[kChunk];
  for (int64_t j = begin; j < end; j += kChunk) {
    const int64_t n = std::min(kChunk, end - j);
    widen(x + j, in, n);
    Chunk a(in, n);
    Chunk(out, n) = 0.5f * a * (1.0f + (a * kInvSqrt2).erf());
    narrow(out, y + j, n);
  }
}

void gelu_backward(const uint16_t* x, const uint16_t* dy, uint16_t* dx, int64_t begin, int64_t end) {
  alignas(64) float in[kChunk], grad[kChunk], out[kChunk];
  for (int64_t j = begin; j < end; j += kChunk) {
    const int64_t n = std::min(kChunk, end - j);
    widen(x + j, in, n);
    widen(dy + j, grad, n);
    Chunk a(in, n);
    const auto cdf = 0.5f * (1.0f + (a * kInvSqrt2).erf());
    const auto pdf = kInvSqrt2Pi * (-0.5f * a.square()).exp();
    Chunk(out, n) = Chunk(grad, n) * (cdf + a * pdf);
    narrow(out, dx + j, n);
  }
}

}  // namespace mapfw::train::kernels
