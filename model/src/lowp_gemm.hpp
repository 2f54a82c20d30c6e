#pragma once
// The engine's bf16 and int8 matrix products (docs/model.md, "Precision"), our
// own kernels in one file: C = A W^T for an fp32 activation matrix A and a
// weight matrix W packed once at load. bf16: W and A rounded to bfloat16, fp32
// accumulation (AVX512_BF16 vdpbf16ps). int8: W symmetric int8 with one scale per
// output channel, A int8 with one scale per row (dynamic), int32 accumulation
// (AVX512_VNNI vpdpbusd). The fp32 engine is the reference; callers check
// cpu_has_bf16() / cpu_has_int8() before calling a kernel (runtime dispatch: the
// kernels are compiled for those instructions whatever the build's -march).
// Scratch comes from the caller, so a product allocates nothing.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mapfw::model::lowp {

bool cpu_has_bf16();  // AVX512F + AVX512BW + AVX512_BF16
bool cpu_has_int8();  // AVX512F + AVX512BW + AVX512_VNNI

inline constexpr int kLanes = 16;  // output columns per packed block (one zmm of fp32)

// W [n x k] as bf16 pairs: block b (columns 16b..16b+15), pair p, lane l holds
// (W[16b+l][2p], W[16b+l][2p+1]); zero padding past n and k.
struct PackedBf16 {
  int n = 0, k = 0, pairs = 0, blocks = 0;
  std::vector<uint16_t> data;
};
// Packs W[i][j] = w[i * rs + j * cs] (i < n, j < k), reusing p's storage: once
// it has held a matrix this large, packing allocates nothing (attention packs
// its keys and values per head with this).
void pack_bf16(const float* w, int n, int k, ptrdiff_t rs, ptrdiff_t cs, PackedBf16& p);

// W [n x k] as int8 quads (same blocking, 4 along k), scale[i] = max |W[i][.]| / 127,
// offset[i] = 128 x sum_j q[i][j] (the activations are stored as q + 128, unsigned).
struct PackedInt8 {
  int n = 0, k = 0, quads = 0, blocks = 0;
  std::vector<int8_t> data;
  std::vector<float> scale;
  std::vector<int32_t> offset;
};
void pack_int8(const float* w, int n, int k, ptrdiff_t rs, PackedInt8& p);

// One thread's activations in low precision, sized once for the largest product.
struct Scratch {
  std::vector<uint16_t> a16;
  std::vector<uint8_t> a8;
  std::vector<float> row_scale;
  void reserve(int rows, int k);
};

// C[m x n] = A[m x k] W^T (accumulate: C +=). A and C row-major, row strides lda
// and ldc in floats; w.k must equal k (checked by the caller).
void gemm_bf16(const float* a, int m, ptrdiff_t lda, const PackedBf16& w, float* c, ptrdiff_t ldc, bool accumulate,
               Scratch& s);
void gemm_int8(const float* a, int m, ptrdiff_t lda, const PackedInt8& w, float* c, ptrdiff_t ldc, bool accumulate,
               Scratch& s);

// fp32 -> bf16, round to nearest even (what vcvtneps2bf16 does for finite values).
uint16_t to_bf16(float x);

}  // namespace mapfw::model::lowp
