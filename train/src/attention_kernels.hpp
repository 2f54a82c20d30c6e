#pragma once
// One (row, head) of the non-causal softmax attention y = softmax(scale q k^T) v and its
// backward pass on bfloat16 inputs (raw 16 bits), with the products on the CPU's AVX512_BF16
// dot products (float32 accumulation) and the 256 x 256 score block kept in cache: a block of
// query rows at a time, the softmax in float32 on the products' float32 results. libtorch's
// path writes and rereads the [B, H, T, T] scores, probabilities and their gradients several
// times per layer (each a bf16 tensor of 16-33 MiB in `tiny`), transposes q, k and v into
// their own tensors and scales q in a pass of its own; here each is read once per block.
//
// Layout: position t of q, k, v (and of their gradients) starts at base + t * stride (bf16
// elements, head_dim contiguous), so the trainer passes pointers into the qkv Linear's packed
// [B, T, 3, H, hd] output directly; y and dy likewise into [B, T, H, hd].
// No torch header: compiled for the build machine's CPU (-march=native, MAPFW_NATIVE).
#include <cstdint>

namespace mapfw::train::kernels {

// Whether this build has the kernels (compiled with AVX512_BF16) and this CPU runs them.
bool bf16_attention_available();

// Whether (length, head_dim) fits the kernels: length a positive multiple of 32, head_dim even.
bool bf16_attention_fits(int64_t length, int64_t head_dim);

struct AttentionHead {
  const uint16_t* q;
  const uint16_t* k;
  const uint16_t* v;
  int64_t qkv_stride;  // elements between positions t and t + 1 of q, k, v
  int64_t length;      // T: queries and keys
  int64_t head_dim;
  float scale;         // 1 / sqrt(head_dim)
};

// y[t] = sum_s softmax_s(scale <q[t], k[s]>) v[s], rounded to bf16; the probabilities, rounded
// to bf16, go to probs in pairs of query rows ([T/2][T] words: row 2i in the low half, row
// 2i + 1 in the high half), the layout the backward pass reads them in.
void bf16_attention_forward(const AttentionHead& head, uint16_t* y, int64_t y_stride, uint32_t* probs);

// Gradients of the forward pass above from dy (and the forward's probs), rounded to bf16;
// dq, dk and dv share one stride (grad_stride) and may point into one packed tensor.
void bf16_attention_backward(const AttentionHead& head, const uint16_t* dy, int64_t dy_stride, const uint32_t* probs,
                             uint16_t* dq, uint16_t* dk, uint16_t* dv, int64_t grad_stride);

}  // namespace mapfw::train::kernels
