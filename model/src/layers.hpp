#pragma once
// The building blocks of the forward pass on row-major Eigen matrices: one row
// per token. Private to the engine (Eigen never appears in a public header).
#include <Eigen/Core>

namespace mapfw::model::layers {

using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using MatRef = Eigen::Ref<RowMat, 0, Eigen::OuterStride<>>;
using ConstMatRef = Eigen::Ref<const RowMat, 0, Eigen::OuterStride<>>;
using ConstMat = Eigen::Map<const RowMat>;
using ConstVec = Eigen::Map<const Eigen::RowVectorXf>;

// out = LayerNorm(x) * weight per row (no bias, biased variance).
void layer_norm(ConstMatRef x, ConstVec weight, float eps, MatRef out);
// out = x / sqrt(mean(x^2) + eps) * weight per row.
void rms_norm(ConstMatRef x, ConstVec weight, float eps, MatRef out);
// Exact GELU, 0.5 x (1 + erf(x / sqrt 2)), in place.
void gelu(MatRef x);
// Row-wise softmax of scale * s, in place.
void softmax_rows(MatRef s, float scale);

// Rotary position embedding tables for one head dimension: angle(p, d) =
// p * base^(-2d/head_dim) for d < head_dim/2.
struct Rope {
  RowMat cos, sin;  // [seq_len, head_dim/2]
  Rope() = default;
  Rope(int seq_len, int head_dim, float base);
};
// Rotates one head's [seq_len, head_dim] block in place, pairs (d, d + head_dim/2)
// (the rotate-half convention). tmp: [seq_len, head_dim/2] scratch.
void apply_rope(MatRef x, const Rope& rope, MatRef tmp);

// Non-causal multi-head attention of one sequence: qkv [L, 3D] (q, k, v
// blocks, heads contiguous inside each) -> out [L, D]. scores: [L, L] scratch.
void attention(MatRef qkv, int heads, MatRef out, MatRef scores);
// The same attention for the query of one position only (q [1, D]) against the
// keys and values of the whole sequence (kv [L, 2D]) -> out [1, D].
void attention_one(ConstMatRef q, ConstMatRef kv, int heads, MatRef out, MatRef scores);

}  // namespace mapfw::model::layers
