// Row softmax and its gradient for the trainer's attention (softmax_kernels.hpp).
#include "softmax_kernels.hpp"

#include <cstring>
#include <vector>

#include <Eigen/Core>

namespace mapfw::train::kernels {

// bfloat16 is the upper half of a float32: widening is exact.
void widen(const uint16_t* in, float* out, int64_t n) {
  for (int64_t j = 0; j < n; ++j) {
    const uint32_t bits = static_cast<uint32_t>(in[j]) << 16;
    std::memcpy(out + j, &bits, sizeof bits);
  }
}

// float32 to bfloat16, rounding to nearest even (as torch's conversion does).
void narrow(const float* in, uint16_t* out, int64_t n) {
  for (int64_t j = 0; j < n; ++j) {
    uint32_t bits;
    std::memcpy(&bits, in + j, sizeof bits);
    out[j] = static_cast<uint16_t>((bits + 0x7FFFu + ((bits >> 16) & 1u)) >> 16);
  }
}

namespace {

using Row = Eigen::Map<Eigen::ArrayXf>;
using ConstRow = Eigen::Map<const Eigen::ArrayXf>;

void softmax_row(const float* x, float* y, int64_t n) {
  ConstRow in(x, n);
  Row out(y, n);
  out = (in - in.maxCoeff()).exp();
  out *= 1.0f / out.sum();
}

void softmax_backward_row(const float* y, const float* dy, float* dx, int64_t n) {
  ConstRow p(y, n), g(dy, n);
  const float dot = (p * g).sum();
  Row(dx, n) = p * (g - dot);
}

}  // namespace

void softmax_rows(const float* x, float* y, int64_t row_begin, int64_t row_end, int64_t n) {
  for (int64_t r = row_begin; r < row_end; ++r) softmax_row(x + r * n, y + r * n, n);
}

void softmax_rows(const uint16_t* x, uint16_t* y, int64_t row_begin, int64_t row_end, int64_t n) {
  std::vector<float> in(static_cast<size_t>(n)), out(static_cast<size_t>(n));
  for (int64_t r = row_begin; r < row_end; ++r) {
    widen(x + r * n, in.data(), n);
    softmax_row(in.data(), out.data(), n);
    narrow(out.data(), y + r * n, n);
  }
}

void softmax_backward_rows(const float* y, const float* dy, float* dx, int64_t row_begin, int64_t row_end, int64_t n) {
  for (int64_t r = row_begin; r < row_end; ++r) softmax_backward_row(y + r * n, dy + r * n, dx + r * n, n);
}

void softmax_backward_rows(const uint16_t* y, const uint16_t* dy, uint16_t* dx, int64_t row_begin, int64_t row_end,
                           int64_t n) {
  std::vector<float> p(static_cast<size_t>(n)), g(static_cast<size_t>(n)), out(static_cast<size_t>(n));
  for (int64_t r = row_begin; r < row_end; ++r) {
    widen(y + r * n, p.data(), n);
    widen(dy + r * n, g.data(), n);
    softmax_backward_row(p.data(), g.data(), out.data(), n);
    narrow(out.data(), dx + r * n, n);
  }
}

}  // namespace mapfw::train::kernels
