#pragma once
// Softmax over contiguous rows and its backward pass, in float arithmetic, for float32 and
// bfloat16 tensors (bf16 passed as its raw 16 bits). The attention over 256 tokens spends
// a third of the CPU step in softmax; libtorch 1.13's bf16 softmax kernels convert element
// by element and are slower than its float32 ones, so the trainer has its own (net.cpp).
// No torch header here: this file is compiled for the build machine's CPU (-march=native,
// MAPFW_NATIVE) so that Eigen's exp uses its widest vectors.
#include <cstdint>

namespace mapfw::train::kernels {

// bf16 <-> float32: widening is exact; narrowing rounds to nearest even, as torch does.
void widen(const uint16_t* in, float* out, int64_t n);
void narrow(const float* in, uint16_t* out, int64_t n);

// y[r, :] = softmax(x[r, :]) for rows [row_begin, row_end) of length n.
void softmax_rows(const float* x, float* y, int64_t row_begin, int64_t row_end, int64_t n);
void softmax_rows(const uint16_t* x, uint16_t* y, int64_t row_begin, int64_t row_end, int64_t n);

// dx[r, :] = y[r, :] * (dy[r, :] - <y[r, :], dy[r, :]>): the gradient through y = softmax(x).
void softmax_backward_rows(const float* y, const float* dy, float* dx, int64_t row_begin, int64_t row_end, int64_t n);
void softmax_backward_rows(const uint16_t* y, const uint16_t* dy, uint16_t* dx, int64_t row_begin, int64_t row_end,
                           int64_t n);

}  // namespace mapfw::train::kernels
