#include "layers.hpp"

#include <unsupported/Eigen/SpecialFunctions>

#include <cmath>
#include <numbers>

namespace mapfw::model::layers {

void layer_norm(ConstMatRef x, ConstVec weight, float eps, MatRef out) {
  const float inv_n = 1.0f / static_cast<float>(x.cols());
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    const float mean = x.row(i).sum() * inv_n;
    const auto centred = x.row(i).array() - mean;
    const float var = centred.square().sum() * inv_n;
    out.row(i).array() = centred * (1.0f / std::sqrt(var + eps)) * weight.array();
  }
}

void rms_norm(ConstMatRef x, ConstVec weight, float eps, MatRef out) {
  const float inv_n = 1.0f / static_cast<float>(x.cols());
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    const float ms = x.row(i).squaredNorm() * inv_n;
    out.row(i).array() = x.row(i).array() * (1.0f / std::sqrt(ms + eps)) * weight.array();
  }
}

void gelu(MatRef x) {
  constexpr float kInvSqrt2 = static_cast<float>(1.0 / std::numbers::sqrt2);
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    auto r = x.row(i).array();
    r = 0.5f * r * (1.0f + (r * kInvSqrt2).erf());
  }
}

void softmax_rows(MatRef s, float scale) {
  for (Eigen::Index i = 0; i < s.rows(); ++i) {
    auto r = s.row(i).array();
    const float m = r.maxCoeff();
    r = ((r - m) * scale).exp();
    r *= 1.0f / r.sum();
  }
}

Rope::Rope(int seq_len, int head_dim, float base) : cos(seq_len, head_dim / 2), sin(seq_len, head_dim / 2) {
  for (int p = 0; p < seq_len; ++p)
    for (int d = 0; d < head_dim / 2; ++d) {
      const double angle = p * std::pow(static_cast<double>(base), -2.0 * d / head_dim);
      cos(p, d) = static_cast<float>(std::cos(angle));
      sin(p, d) = static_cast<float>(std::sin(angle));
    }
}

void apply_rope(MatRef x, const Rope& rope, MatRef tmp) {
  const Eigen::Index half = rope.cos.cols();
  auto first = x.leftCols(half).array();
  auto second = x.rightCols(half).array();
  tmp.array() = first;
  first = first * rope.cos.array() - second * rope.sin.array();
  second = second * rope.cos.array() + tmp.array() * rope.sin.array();
}

void attention(MatRef qkv, int heads, MatRef out, MatRef scores) {
  const Eigen::Index d = out.cols(), hd = d / heads;
  const float scale = 1.0f / std::sqrt(static_cast<float>(hd));
  for (int h = 0; h < heads; ++h) {
    const auto q = qkv.middleCols(h * hd, hd);
    const auto k = qkv.middleCols(d + h * hd, hd);
    const auto v = qkv.middleCols(2 * d + h * hd, hd);
    scores.noalias() = q * k.transpose();
    softmax_rows(scores, scale);
    out.middleCols(h * hd, hd).noalias() = scores * v;
  }
}

void attention_one(ConstMatRef q, ConstMatRef kv, int heads, MatRef out, MatRef scores) {
  const Eigen::Index d = out.cols(), hd = d / heads;
  const float scale = 1.0f / std::sqrt(static_cast<float>(hd));
  for (int h = 0; h < heads; ++h) {
    const auto k = kv.middleCols(h * hd, hd);
    const auto v = kv.middleCols(d + h * hd, hd);
    scores.noalias() = q.middleCols(h * hd, hd) * k.transpose();
    softmax_rows(scores, scale);
    out.middleCols(h * hd, hd).noalias() = scores * v;
  }
}

}  // namespace mapfw::model::layers
