// bf16 and int8 kernels (lowp_gemm.hpp). Everything that allocates or uses the
// standard library is compiled for the build's target; only the kernels between
// the target pragmas use AVX-512 instructions, and they run only where
// cpu_has_bf16() / cpu_has_int8() said so.
#include "lowp_gemm.hpp"

#include <immintrin.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

namespace mapfw::model::lowp {

bool cpu_has_bf16() {
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512bf16");
}

bool cpu_has_int8() {
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512vnni");
}

uint16_t to_bf16(float x) {
  const uint32_t u = std::bit_cast<uint32_t>(x);
  if ((u & 0x7fffffffu) > 0x7f800000u) return static_cast<uint16_t>((u >> 16) | 0x40);  // NaN stays NaN
  return static_cast<uint16_t>((u + 0x7fffu + ((u >> 16) & 1u)) >> 16);
}

namespace {
void pack_bf16_rows(const float* w, int n, int k, ptrdiff_t rs, uint16_t* out);
void pack_bf16_columns(const float* w, int n, int k, ptrdiff_t cs, uint16_t* out);
}  // namespace

void pack_bf16(const float* w, int n, int k, ptrdiff_t rs, ptrdiff_t cs, PackedBf16& p) {
  p.n = n;
  p.k = k;
  p.pairs = (k + 1) / 2;
  p.blocks = (n + kLanes - 1) / kLanes;
  const size_t size = static_cast<size_t>(p.blocks) * p.pairs * kLanes * 2;
  if (p.data.size() < size) p.data.resize(size);
  uint16_t* out = p.data.data();
  // The attention packs a head's keys (rows contiguous) and values (columns
  // contiguous) per observation: vectorised; the weights (once) take the loop below.
  if (cpu_has_bf16() && cs == 1 && k % 2 == 0 && k <= 256) return pack_bf16_rows(w, n, k, rs, out);
  if (cpu_has_bf16() && rs == 1 && k % 2 == 0) return pack_bf16_columns(w, n, k, cs, out);
  for (int b = 0; b < p.blocks; ++b)
    for (int q = 0; q < p.pairs; ++q)
      for (int l = 0; l < kLanes; ++l)
        for (int e = 0; e < 2; ++e) {
          const int i = b * kLanes + l, j = 2 * q + e;
          *out++ = i < n && j < k ? to_bf16(w[i * rs + j * cs]) : 0;
        }
}

void pack_int8(const float* w, int n, int k, ptrdiff_t rs, PackedInt8& p) {
  p.n = n;
  p.k = k;
  p.quads = (k + 3) / 4;
  p.blocks = (n + kLanes - 1) / kLanes;
  p.data.assign(static_cast<size_t>(p.blocks) * p.quads * kLanes * 4, 0);
  p.scale.assign(static_cast<size_t>(p.blocks) * kLanes, 0.0f);
  p.offset.assign(p.scale.size(), 0);
  std::vector<int8_t> q(static_cast<size_t>(k));
  for (int i = 0; i < n; ++i) {
    float max_abs = 0;
    for (int j = 0; j < k; ++j) max_abs = std::max(max_abs, std::abs(w[i * rs + j]));
    const float scale = max_abs > 0 ? max_abs / 127.0f : 1.0f;
    int32_t sum = 0;
    for (int j = 0; j < k; ++j) {
      q[j] = static_cast<int8_t>(std::clamp(std::nearbyint(w[i * rs + j] / scale), -127.0f, 127.0f));
      sum += q[j];
    }
    p.scale[i] = scale;
    p.offset[i] = 128 * sum;
    const int b = i / kLanes, l = i % kLanes;
    for (int j = 0; j < k; ++j) p.data[((static_cast<size_t>(b) * p.quads + j / 4) * kLanes + l) * 4 + j % 4] = q[j];
  }
}

void Scratch::reserve(int rows, int k) {
  const size_t padded = static_cast<size_t>(rows) * ((k + 3) / 4 * 4);
  if (a16.size() < padded) a16.resize(padded);
  if (a8.size() < padded) a8.resize(padded);
  if (row_scale.size() < static_cast<size_t>(rows)) row_scale.resize(static_cast<size_t>(rows));
}

namespace {

#pragma GCC push_options
#pragma GCC target("avx512f,avx512bw,avx512dq,avx512vl,avx512bf16,avx512vnni")
// GCC 12's own _mm512_cvtepi32_ps passes an undefined vector as the unused
// merge source and then warns about it inside its header.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"

inline __mmask16 lane_mask(int valid) {
  return valid >= kLanes ? __mmask16(0xffff) : valid <= 0 ? __mmask16(0) : __mmask16((1u << valid) - 1);
}

// A's rows as bf16, `pairs` 32-bit pairs a row (zero past k).
void convert_bf16(const float* a, int m, ptrdiff_t lda, int k, int pairs, uint16_t* out) {
  for (int i = 0; i < m; ++i) {
    const float* row = a + i * lda;
    uint16_t* o = out + static_cast<ptrdiff_t>(i) * pairs * 2;
    for (int j = 0; j < 2 * pairs; j += kLanes) {
      const __m512 x = _mm512_maskz_loadu_ps(lane_mask(k - j), row + j);
      const __m256bh h = _mm512_cvtneps_pbh(x);
      _mm256_mask_storeu_epi16(o + j, lane_mask(2 * pairs - j), (__m256i)h);
    }
  }
}

// A's rows as q + 128 (unsigned), q = round(a / scale), scale = max |row| / 127;
// `quads` 32-bit quads a row (128, i.e. zero, past k).
void quantize_u8(const float* a, int m, ptrdiff_t lda, int k, int quads, uint8_t* out, float* scale) {
  const __m512i shift = _mm512_set1_epi32(128);
  for (int i = 0; i < m; ++i) {
    const float* row = a + i * lda;
    __m512 mx = _mm512_setzero_ps();
    for (int j = 0; j < k; j += kLanes) mx = _mm512_max_ps(mx, _mm512_abs_ps(_mm512_maskz_loadu_ps(lane_mask(k - j), row + j)));
    const float max_abs = _mm512_reduce_max_ps(mx);
    scale[i] = max_abs > 0 ? max_abs / 127.0f : 0.0f;
    const __m512 inv = _mm512_set1_ps(max_abs > 0 ? 127.0f / max_abs : 0.0f);
    uint8_t* o = out + static_cast<ptrdiff_t>(i) * quads * 4;
    for (int j = 0; j < 4 * quads; j += kLanes) {
      const __m512 x = _mm512_maskz_loadu_ps(lane_mask(k - j), row + j);
      const __m512i q = _mm512_add_epi32(_mm512_cvtps_epi32(_mm512_mul_ps(x, inv)), shift);
      _mm_mask_storeu_epi8(o + j, lane_mask(4 * quads - j), _mm512_cvtusepi32_epi8(q));
    }
  }
}

// acc += the dot products of x's unsigned and w's signed byte quads (vpdpbusd), in
// place: with the intrinsic GCC 12 copies the accumulators between registers and
// spills them, which cost the int8 tile a third of its speed (230 against 370
// GMAC per CPU second on a 256 x 640 x 160 product).
inline void dpbusd(__m512i& acc, __m512i x, __m512i w) { asm("vpdpbusd %2, %1, %0" : "+v"(acc) : "v"(x), "v"(w)); }

// Rows of W contiguous (w[i * rs + j]), k even and at most 256: each 16 rows are
// rounded into a [16][k] buffer, and the pairs gathered column by column.
void pack_bf16_rows(const float* w, int n, int k, ptrdiff_t rs, uint16_t* out) {
  alignas(64) uint16_t rows[kLanes * 256];
  const int pairs = k / 2;
  const __m512i index = _mm512_mullo_epi32(_mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
                                           _mm512_set1_epi32(pairs));
  for (int b = 0; b * kLanes < n; ++b) {
    for (int l = 0; l < kLanes; ++l) {
      const int i = b * kLanes + l;
      for (int j = 0; j < k; j += kLanes) {
        const __m512 x = i < n ? _mm512_maskz_loadu_ps(lane_mask(k - j), w + i * rs + j) : _mm512_setzero_ps();
        _mm256_mask_storeu_epi16(rows + l * k + j, lane_mask(k - j), (__m256i)_mm512_cvtneps_pbh(x));
      }
    }
    const int* base = reinterpret_cast<const int*>(rows);
    for (int q = 0; q < pairs; ++q)
      _mm512_storeu_si512(out + (static_cast<ptrdiff_t>(b) * pairs + q) * 2 * kLanes, _mm512_i32gather_epi32(index, base + q, 4));
  }
}

// Columns of W contiguous (w[i + j * cs]), k even: W's pair (j, j+1) of 16
// consecutive rows is two 16-float loads, rounded and interleaved.
void pack_bf16_columns(const float* w, int n, int k, ptrdiff_t cs, uint16_t* out) {
  alignas(64) static constexpr uint16_t kInterleave[32] = {0, 16, 1, 17, 2,  18, 3,  19, 4,  20, 5,  21, 6,  22, 7,  23,
                                                            8, 24, 9, 25, 10, 26, 11, 27, 12, 28, 13, 29, 14, 30, 15, 31};
  const __m512i interleave = _mm512_load_si512(kInterleave);
  const int pairs = k / 2;
  for (int b = 0; b * kLanes < n; ++b) {
    const __mmask16 m = lane_mask(n - b * kLanes);
    for (int q = 0; q < pairs; ++q) {
      const __m512 even = _mm512_maskz_loadu_ps(m, w + b * kLanes + (2 * q) * cs);
      const __m512 odd = _mm512_maskz_loadu_ps(m, w + b * kLanes + (2 * q + 1) * cs);
      const __m512i both = (__m512i)_mm512_cvtne2ps_pbh(odd, even);  // even's 16 values, then odd's
      _mm512_storeu_si512(out + (static_cast<ptrdiff_t>(b) * pairs + q) * 2 * kLanes, _mm512_permutexvar_epi16(interleave, both));
    }
  }
}

// MR rows x NB blocks of C from `pairs` bf16 pairs; valid: columns of the last block.
template <int MR, int NB>
void tile_bf16(const uint32_t* a, ptrdiff_t a_pairs, const uint16_t* b, ptrdiff_t b_block, int pairs, float* c,
               ptrdiff_t ldc, int valid, bool accumulate) {
  __m512 r[MR][NB];
  __mmask16 mask[NB];
#pragma GCC unroll 4
  for (int j = 0; j < NB; ++j) mask[j] = j == NB - 1 ? lane_mask(valid) : __mmask16(0xffff);
#pragma GCC unroll 8
  for (int i = 0; i < MR; ++i)
#pragma GCC unroll 4
    for (int j = 0; j < NB; ++j)
      r[i][j] = accumulate ? _mm512_maskz_loadu_ps(mask[j], c + i * ldc + j * kLanes) : _mm512_setzero_ps();
  for (int p = 0; p < pairs; ++p) {
    __m512bh w[NB];
#pragma GCC unroll 4
    for (int j = 0; j < NB; ++j) w[j] = (__m512bh)_mm512_loadu_si512(b + j * b_block + p * 2 * kLanes);
#pragma GCC unroll 8
    for (int i = 0; i < MR; ++i) {
      const __m512bh x = (__m512bh)_mm512_set1_epi32(static_cast<int>(a[i * a_pairs + p]));
#pragma GCC unroll 4
      for (int j = 0; j < NB; ++j) r[i][j] = _mm512_dpbf16_ps(r[i][j], x, w[j]);
    }
  }
#pragma GCC unroll 8
  for (int i = 0; i < MR; ++i)
#pragma GCC unroll 4
    for (int j = 0; j < NB; ++j) _mm512_mask_storeu_ps(c + i * ldc + j * kLanes, mask[j], r[i][j]);
}

template <int MR, int NB>
void tile_int8(const uint32_t* a, ptrdiff_t a_quads, const float* a_scale, const int8_t* b, ptrdiff_t b_block,
               const float* w_scale, const int32_t* w_offset, int quads, float* c, ptrdiff_t ldc, int valid,
               bool accumulate) {
  __m512i r[MR][NB];
#pragma GCC unroll 8
  for (int i = 0; i < MR; ++i)
#pragma GCC unroll 4
    for (int j = 0; j < NB; ++j) r[i][j] = _mm512_setzero_si512();
  for (int p = 0; p < quads; ++p) {
    __m512i w[NB];
#pragma GCC unroll 4
    for (int j = 0; j < NB; ++j) w[j] = _mm512_loadu_si512(b + j * b_block + p * 4 * kLanes);
#pragma GCC unroll 8
    for (int i = 0; i < MR; ++i) {
      const __m512i x = _mm512_set1_epi32(static_cast<int>(a[i * a_quads + p]));
#pragma GCC unroll 4
      for (int j = 0; j < NB; ++j) dpbusd(r[i][j], x, w[j]);
    }
  }
#pragma GCC unroll 4
  for (int j = 0; j < NB; ++j) {
    const __mmask16 mask = j == NB - 1 ? lane_mask(valid) : __mmask16(0xffff);
    const __m512 ws = _mm512_loadu_ps(w_scale + j * kLanes);
    const __m512i wo = _mm512_loadu_si512(w_offset + j * kLanes);
#pragma GCC unroll 8
    for (int i = 0; i < MR; ++i) {
      float* out = c + i * ldc + j * kLanes;
      __m512 v = _mm512_mul_ps(_mm512_cvtepi32_ps(_mm512_sub_epi32(r[i][j], wo)),
                               _mm512_mul_ps(ws, _mm512_set1_ps(a_scale[i])));
      if (accumulate) v = _mm512_add_ps(v, _mm512_maskz_loadu_ps(mask, out));
      _mm512_mask_storeu_ps(out, mask, v);
    }
  }
}

constexpr int kRows = 8;  // rows of a full tile (MR); the blocks of a tile: 2 (NB), 1 for an odd last one

template <int MR>
void rows_bf16(const uint32_t* a, ptrdiff_t a_pairs, const PackedBf16& w, float* c, ptrdiff_t ldc, bool accumulate) {
  const ptrdiff_t b_block = static_cast<ptrdiff_t>(w.pairs) * 2 * kLanes;
  const int last = w.n - (w.blocks - 1) * kLanes;
  int j = 0;
  for (; j + 2 <= w.blocks; j += 2)
    tile_bf16<MR, 2>(a, a_pairs, w.data.data() + j * b_block, b_block, w.pairs, c + j * kLanes, ldc,
                     j + 2 == w.blocks ? last : kLanes, accumulate);
  if (j < w.blocks)
    tile_bf16<MR, 1>(a, a_pairs, w.data.data() + j * b_block, b_block, w.pairs, c + j * kLanes, ldc, last, accumulate);
}

template <int MR>
void rows_int8(const uint32_t* a, ptrdiff_t a_quads, const float* a_scale, const PackedInt8& w, float* c, ptrdiff_t ldc,
               bool accumulate) {
  const ptrdiff_t b_block = static_cast<ptrdiff_t>(w.quads) * 4 * kLanes;
  const int last = w.n - (w.blocks - 1) * kLanes;
  int j = 0;
  for (; j + 2 <= w.blocks; j += 2)
    tile_int8<MR, 2>(a, a_quads, a_scale, w.data.data() + j * b_block, b_block, w.scale.data() + j * kLanes,
                     w.offset.data() + j * kLanes, w.quads, c + j * kLanes, ldc, j + 2 == w.blocks ? last : kLanes,
                     accumulate);
  if (j < w.blocks)
    tile_int8<MR, 1>(a, a_quads, a_scale, w.data.data() + j * b_block, b_block, w.scale.data() + j * kLanes,
                     w.offset.data() + j * kLanes, w.quads, c + j * kLanes, ldc, last, accumulate);
}

void kernel_bf16(const float* a, int m, ptrdiff_t lda, const PackedBf16& w, float* c, ptrdiff_t ldc, bool accumulate,
                 uint16_t* a16) {
  convert_bf16(a, m, lda, w.k, w.pairs, a16);
  const auto* pairs = reinterpret_cast<const uint32_t*>(a16);
  int i = 0;
  for (; i + kRows <= m; i += kRows) rows_bf16<kRows>(pairs + i * w.pairs, w.pairs, w, c + i * ldc, ldc, accumulate);
  for (; i < m; ++i) rows_bf16<1>(pairs + i * w.pairs, w.pairs, w, c + i * ldc, ldc, accumulate);
}

void kernel_int8(const float* a, int m, ptrdiff_t lda, const PackedInt8& w, float* c, ptrdiff_t ldc, bool accumulate,
                 uint8_t* a8, float* a_scale) {
  quantize_u8(a, m, lda, w.k, w.quads, a8, a_scale);
  const auto* quads = reinterpret_cast<const uint32_t*>(a8);
  int i = 0;
  for (; i + kRows <= m; i += kRows)
    rows_int8<kRows>(quads + i * w.quads, w.quads, a_scale + i, w, c + i * ldc, ldc, accumulate);
  for (; i < m; ++i) rows_int8<1>(quads + i * w.quads, w.quads, a_scale + i, w, c + i * ldc, ldc, accumulate);
}

#pragma GCC diagnostic pop
#pragma GCC pop_options

}  // namespace

void gemm_bf16(const float* a, int m, ptrdiff_t lda, const PackedBf16& w, float* c, ptrdiff_t ldc, bool accumulate,
               Scratch& s) {
  s.reserve(m, w.k);  // allocates only the first time a product this large runs
  kernel_bf16(a, m, lda, w, c, ldc, accumulate, s.a16.data());
}

void gemm_int8(const float* a, int m, ptrdiff_t lda, const PackedInt8& w, float* c, ptrdiff_t ldc, bool accumulate,
               Scratch& s) {
  s.reserve(m, w.k);
  kernel_int8(a, m, lda, w, c, ldc, accumulate, s.a8.data(), s.row_scale.data());
}

}  // namespace mapfw::model::lowp
