#pragma once
// The MLP's exact GELU, x * Phi(x) = 0.5 x (1 + erf(x / sqrt 2)), and its gradient on bfloat16
// tensors (raw 16 bits), float arithmetic inside and one rounding of the result, as
// libtorch's bf16 kernels compute it; those convert and evaluate erf element by element
// and took a fifth of the bf16 CPU step in `tiny`. Eigen's vectorised erf and exp here.
// No torch header: compiled for the build machine's CPU (-march=native, MAPFW_NATIVE).
#include <cstdint>

namespace mapfw::train::kernels {

// y[j] = gelu(x[j]) for j in [begin, end).
void gelu_forward(const uint16_t* x, uint16_t* y, int64_t begin, int64_t end);

// dx[j] = dy[j] * gelu'(x[j]), gelu'(x) = Phi(x) + x phi(x), for j in [begin, end).
void gelu_backward(const uint16_t* x, const uint16_t* dy, uint16_t* dx, int64_t begin, int64_t end);

}  // namespace mapfw::train::kernels
