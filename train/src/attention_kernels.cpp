// The trainer's bf16 attention on AVX512_BF16 dot products (attention_kernels.hpp).
#include "attention_kernels.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <vector>

#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512VL__) && defined(__AVX512BF16__)
#define MAPFW_BF16_ATTENTION 1
#include <immintrin.h>

#include <Eigen/Core>
#endif

namespace mapfw::train::kernels {

bool bf16_attention_fits(int64_t length, int64_t head_dim) {
  return length > 0 && length % 32 == 0 && head_dim > 0 && head_dim % 2 == 0;
}

#if MAPFW_BF16_ATTENTION

namespace {

constexpr int64_t kRows = 16;  // query rows per block: their scores (16 x T floats) stay in L1

// Products work on words that hold two bf16 values along the contracted dimension (the low
// half first), the operand layout of vdpbf16ps.
uint32_t word_at(const uint32_t* p) {
  uint32_t w;
  std::memcpy(&w, p, sizeof w);
  return w;
}

const uint32_t* words(const uint16_t* p) { return reinterpret_cast<const uint32_t*>(p); }

// C[MR][up to 32 columns] = sum_kp A(i, kp) . B[kp][columns]: A(i, kp) the word at a[i * sam + kp * sak]
// (broadcast), B's row kp at b + kp * sbk (masked to the block's columns).
template <int MR, bool kTwo>
void tile(const uint32_t* a, int64_t sam, int64_t sak, const uint32_t* b, int64_t sbk, int64_t kp_count, float* c,
          int64_t ldc, __mmask16 m0, __mmask16 m1) {
  // Accumulators as named variables: GCC keeps an array of them in registers but also
  // stores it to the stack on every iteration, which halves the kernel's speed.
  __m512 c0 = _mm512_setzero_ps(), c1 = c0, c2 = c0, c3 = c0, c4 = c0, c5 = c0, c6 = c0, c7 = c0;
  __m512 d0 = c0, d1 = c0, d2 = c0, d3 = c0, d4 = c0, d5 = c0, d6 = c0, d7 = c0;
  for (int64_t kp = 0; kp < kp_count; ++kp) {
    const uint32_t* row = b + kp * sbk;
    const auto b0 = (__m512bh)_mm512_maskz_loadu_epi32(m0, row);
    __m512bh b1{};
    if constexpr (kTwo) b1 = (__m512bh)_mm512_maskz_loadu_epi32(m1, row + 16);
    const uint32_t* col = a + kp * sak;
    const auto step = [&](__m512& x, __m512& y, int i) {
      const auto ai = (__m512bh)_mm512_set1_epi32(static_cast<int>(word_at(col + i * sam)));
      x = _mm512_dpbf16_ps(x, ai, b0);
      if constexpr (kTwo) y = _mm512_dpbf16_ps(y, ai, b1);
    };
    step(c0, d0, 0);
    if constexpr (MR > 1) step(c1, d1, 1);
    if constexpr (MR > 2) step(c2, d2, 2);
    if constexpr (MR > 3) step(c3, d3, 3);
    if constexpr (MR > 4) step(c4, d4, 4);
    if constexpr (MR > 5) step(c5, d5, 5);
    if constexpr (MR > 6) step(c6, d6, 6);
    if constexpr (MR > 7) step(c7, d7, 7);
  }
  const __m512 first[8] = {c0, c1, c2, c3, c4, c5, c6, c7}, second[8] = {d0, d1, d2, d3, d4, d5, d6, d7};
  for (int i = 0; i < MR; ++i) {
    _mm512_mask_storeu_ps(c + i * ldc, m0, first[i]);
    if constexpr (kTwo) _mm512_mask_storeu_ps(c + i * ldc + 16, m1, second[i]);
  }
}

template <bool kTwo>
void tile_rows(int rows, const uint32_t* a, int64_t sam, int64_t sak, const uint32_t* b, int64_t sbk,
               int64_t kp_count, float* c, int64_t ldc, __mmask16 m0, __mmask16 m1) {
  switch (rows) {
    case 8: return tile<8, kTwo>(a, sam, sak, b, sbk, kp_count, c, ldc, m0, m1);
    case 7: return tile<7, kTwo>(a, sam, sak, b, sbk, kp_count, c, ldc, m0, m1);
    case 6: return tile<6, kTwo>(a, sam, sak, b, sbk, kp_count, c, ldc, m0, m1);
    case 5: return tile<5, kTwo>(a, sam, sak, b, sbk, kp_count, c, ldc, m0, m1);
    case 4: return tile<4, kTwo>(a, sam, sak, b, sbk, kp_count, c, ldc, m0, m1);
    case 3: return tile<3, kTwo>(a, sam, sak, b, sbk, kp_count, c, ldc, m0, m1);
    case 2: return tile<2, kTwo>(a, sam, sak, b, sbk, kp_count, c, ldc, m0, m1);
    default: return tile<1, kTwo>(a, sam, sak, b, sbk, kp_count, c, ldc, m0, m1);
  }
}

__mmask16 lanes(int64_t n) { return n >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << n) - 1); }

// C[M][N] (float32, leading dimension ldc) = A . B over kp_count words, in blocks of 8 rows x 32 columns.
void gemm(int64_t m_count, int64_t n_count, int64_t kp_count, const uint32_t* a, int64_t sam, int64_t sak,
          const uint32_t* b, int64_t sbk, float* c, int64_t ldc) {
  for (int64_t n0 = 0; n0 < n_count; n0 += 32) {
    const int64_t width = std::min<int64_t>(32, n_count - n0);
    const __mmask16 m0 = lanes(width), m1 = width > 16 ? lanes(width - 16) : 0;
    for (int64_t m = 0; m < m_count; m += 8) {
      const int rows = static_cast<int>(std::min<int64_t>(8, m_count - m));
      if (m1) {
        tile_rows<true>(rows, a + m * sam, sam, sak, b + n0, sbk, kp_count, c + m * ldc + n0, ldc, m0, m1);
      } else {
        tile_rows<false>(rows, a + m * sam, sam, sak, b + n0, sbk, kp_count, c + m * ldc + n0, ldc, m0, m1);
      }
    }
  }
}

// out[j] = bf16(scale * in[j]), rounding to nearest even.
void store_bf16(const float* in, uint16_t* out, int64_t n, float scale) {
  const __m512 s = _mm512_set1_ps(scale);
  for (int64_t j = 0; j < n; j += 16) {
    const __mmask16 m = lanes(n - j);
    const __m256bh h = _mm512_cvtneps_pbh(_mm512_mul_ps(_mm512_maskz_loadu_ps(m, in + j), s));
    _mm256_mask_storeu_epi16(out + j, m, (__m256i)h);
  }
}

// Words of two consecutive rows: out[r * width + j] = (x[2r][j], x[2r + 1][j]) for r < rows / 2.
void pairs_of_rows(const uint16_t* x, int64_t stride, int64_t rows, int64_t width, uint32_t* out) {
  for (int64_t r = 0; r + 1 < rows; r += 2) {
    const uint16_t* even = x + r * stride;
    const uint16_t* odd = even + stride;
    uint32_t* dst = out + (r / 2) * width;
    for (int64_t j = 0; j < width; j += 16) {
      const __mmask16 m = lanes(width - j);
      const __m512i lo = _mm512_cvtepu16_epi32(_mm256_maskz_loadu_epi16(m, even + j));
      const __m512i hi = _mm512_slli_epi32(_mm512_cvtepu16_epi32(_mm256_maskz_loadu_epi16(m, odd + j)), 16);
      _mm512_mask_storeu_epi32(dst + j, m, _mm512_or_si512(lo, hi));
    }
  }
}

// Words of each row, transposed: out[p * rows + r] = (x[r][2p], x[r][2p + 1]) for p < width / 2.
void pairs_of_columns(const uint16_t* x, int64_t stride, int64_t rows, int64_t width, uint32_t* out) {
  const int64_t pairs = width / 2;
  for (int64_t r = 0; r < rows; ++r) {
    const uint32_t* src = words(x + r * stride);
    for (int64_t p = 0; p < pairs; ++p) out[p * rows + r] = word_at(src + p);
  }
}

struct Scratch {
  std::vector<uint32_t> k_cols, v_cols, v_rows, k_rows, q_rows, dy_rows, ds_pairs;
  std::vector<float> scores, out, full;
  std::vector<uint16_t> tile;

  void fit(int64_t length, int64_t head_dim) {
    const auto words_t = static_cast<size_t>(length / 2 * head_dim);
    for (auto* v : {&k_cols, &v_cols, &v_rows, &k_rows, &q_rows, &dy_rows}) v->resize(words_t);
    ds_pairs.resize(static_cast<size_t>(length / 2 * length));
    scores.resize(static_cast<size_t>(kRows * length));
    tile.resize(static_cast<size_t>(kRows * length));
    out.resize(static_cast<size_t>(kRows * head_dim));
    full.resize(static_cast<size_t>(length * head_dim));
  }
};

Scratch& scratch(int64_t length, int64_t head_dim) {
  thread_local Scratch s;
  s.fit(length, head_dim);
  return s;
}

// In place: row = softmax(scale * row), float32.
void scaled_softmax(float* row, int64_t n, float scale) {
  Eigen::Map<Eigen::ArrayXf> x(row, n);
  x = ((x - x.maxCoeff()) * scale).exp();
  x *= 1.0f / x.sum();
}

}  // namespace

bool bf16_attention_available() {
  static const bool ok = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
                         __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bf16");
  return ok;
}

void bf16_attention_forward(const AttentionHead& h, uint16_t* y, int64_t y_stride, uint32_t* probs) {
  const int64_t T = h.length, hd = h.head_dim, stride = h.qkv_stride;
  Scratch& s = scratch(T, hd);
  pairs_of_columns(h.k, stride, T, hd, s.k_cols.data());  // [hd/2][T]: B of q k^T
  pairs_of_rows(h.v, stride, T, hd, s.v_rows.data());     // [T/2][hd]: B of p v
  for (int64_t r0 = 0; r0 < T; r0 += kRows) {
    const int64_t rows = std::min(kRows, T - r0);
    gemm(rows, T, hd / 2, words(h.q + r0 * stride), stride / 2, 1, s.k_cols.data(), T, s.scores.data(), T);
    for (int64_t i = 0; i < rows; ++i) {
      scaled_softmax(s.scores.data() + i * T, T, h.scale);
      store_bf16(s.scores.data() + i * T, s.tile.data() + i * T, T, 1.0f);
    }
    pairs_of_rows(s.tile.data(), T, rows, T, probs + (r0 / 2) * T);
    gemm(rows, hd, T / 2, words(s.tile.data()), T / 2, 1, s.v_rows.data(), hd, s.out.data(), hd);
    for (int64_t i = 0; i < rows; ++i) store_bf16(s.out.data() + i * hd, y + (r0 + i) * y_stride, hd, 1.0f);
  }
}

void bf16_attention_backward(const AttentionHead& h, const uint16_t* dy, int64_t dy_stride, const uint32_t* probs,
                             uint16_t* dq, uint16_t* dk, uint16_t* dv, int64_t grad_stride) {
  const int64_t T = h.length, hd = h.head_dim, stride = h.qkv_stride;
  Scratch& s = scratch(T, hd);
  pairs_of_columns(h.v, stride, T, hd, s.v_cols.data());  // [hd/2][T]: B of dy v^T
  pairs_of_rows(h.k, stride, T, hd, s.k_rows.data());     // [T/2][hd]: B of ds k
  pairs_of_rows(h.q, stride, T, hd, s.q_rows.data());     // [T/2][hd]: B of ds^T q
  pairs_of_rows(dy, dy_stride, T, hd, s.dy_rows.data());  // [T/2][hd]: B of p^T dy
  const __m512i high = _mm512_set1_epi32(static_cast<int>(0xFFFF0000u));
  for (int64_t r0 = 0; r0 < T; r0 += kRows) {
    const int64_t rows = std::min(kRows, T - r0);
    float* dp = s.scores.data();
    gemm(rows, T, hd / 2, words(dy + r0 * dy_stride), dy_stride / 2, 1, s.v_cols.data(), T, dp, T);
    // ds = p * (dp - <p, dp>) for two query rows at a time (one word of probs holds both).
    for (int64_t i = 0; i < rows; i += 2) {
      const uint32_t* pw = probs + ((r0 + i) / 2) * T;
      float* g0 = dp + i * T;
      float* g1 = g0 + T;
      __m512 dot0 = _mm512_setzero_ps(), dot1 = _mm512_setzero_ps();
      for (int64_t j = 0; j < T; j += 16) {
        const __m512i w = _mm512_loadu_si512(pw + j);
        dot0 = _mm512_fmadd_ps(_mm512_castsi512_ps(_mm512_slli_epi32(w, 16)), _mm512_loadu_ps(g0 + j), dot0);
        dot1 = _mm512_fmadd_ps(_mm512_castsi512_ps(_mm512_and_si512(w, high)), _mm512_loadu_ps(g1 + j), dot1);
      }
      const __m512 d0 = _mm512_set1_ps(_mm512_reduce_add_ps(dot0)), d1 = _mm512_set1_ps(_mm512_reduce_add_ps(dot1));
      uint16_t* t0 = s.tile.data() + i * T;
      uint16_t* t1 = t0 + T;
      uint32_t* pairs = s.ds_pairs.data() + ((r0 + i) / 2) * T;
      for (int64_t j = 0; j < T; j += 16) {
        const __m512i w = _mm512_loadu_si512(pw + j);
        const __m512 p0 = _mm512_castsi512_ps(_mm512_slli_epi32(w, 16));
        const __m512 p1 = _mm512_castsi512_ps(_mm512_and_si512(w, high));
        const __m256i h0 = (__m256i)_mm512_cvtneps_pbh(_mm512_mul_ps(p0, _mm512_sub_ps(_mm512_loadu_ps(g0 + j), d0)));
        const __m256i h1 = (__m256i)_mm512_cvtneps_pbh(_mm512_mul_ps(p1, _mm512_sub_ps(_mm512_loadu_ps(g1 + j), d1)));
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(t0 + j), h0);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(t1 + j), h1);
        _mm512_storeu_si512(pairs + j,
                            _mm512_or_si512(_mm512_cvtepu16_epi32(h0), _mm512_slli_epi32(_mm512_cvtepu16_epi32(h1), 16)));
      }
    }
    gemm(rows, hd, T / 2, words(s.tile.data()), T / 2, 1, s.k_rows.data(), hd, s.out.data(), hd);
    for (int64_t i = 0; i < rows; ++i) store_bf16(s.out.data() + i * hd, dq + (r0 + i) * grad_stride, hd, h.scale);
  }
  // dk = scale ds^T q and dv = p^T dy: the contraction runs over query pairs, the words of ds_pairs and probs.
  gemm(T, hd, T / 2, s.ds_pairs.data(), 1, T, s.q_rows.data(), hd, s.full.data(), hd);
  for (int64_t t = 0; t < T; ++t) store_bf16(s.full.data() + t * hd, dk + t * grad_stride, hd, h.scale);
  gemm(T, hd, T / 2, probs, 1, T, s.dy_rows.data(), hd, s.full.data(), hd);
  for (int64_t t = 0; t < T; ++t) store_bf16(s.full.data() + t * hd, dv + t * grad_stride, hd, 1.0f);
}

#else  // built without AVX512_BF16: the trainer keeps libtorch's attention (net.cpp checks available())

bool bf16_attention_available() { return false; }

void bf16_attention_forward(const AttentionHead&, uint16_t*, int64_t, uint32_t*) {
  throw std::logic_error("bf16_attention_forward: this build has no AVX512_BF16 kernels");
}

void bf16_attention_backward(const AttentionHead&, const uint16_t*, int64_t, const uint32_t*, uint16_t*, uint16_t*,
                             uint16_t*, int64_t) {
  throw std::logic_error("bf16_attention_backward: this build has no AVX512_BF16 kernels");
}

#endif

}  // namespace mapfw::train::kernels
