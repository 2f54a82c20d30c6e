#include "reference_model.hpp"

#include <cmath>
#include <string>

namespace reference {

using mapfw::model::ModelConfig;
using mapfw::model::Weights;

namespace {

double at(const Weights& w, const std::string& name, int64_t r, int64_t c) {
  const auto& s = w.spec(name);
  return w.tensor(name)[static_cast<size_t>(r * s.shape[1] + c)];
}
double at(const Weights& w, const std::string& name, int64_t i) { return w.tensor(name)[static_cast<size_t>(i)]; }

// y = x W^T (+ b), W stored [out][in].
Matrix linear(const Matrix& x, const Weights& w, const std::string& weight, const std::string& bias = "") {
  const auto& s = w.spec(weight);
  const auto W = w.tensor(weight);
  Matrix y(x.size(), std::vector<double>(s.shape[0], 0.0));
  for (size_t r = 0; r < x.size(); ++r)
    for (int64_t o = 0; o < s.shape[0]; ++o) {
      double acc = bias.empty() ? 0.0 : w.tensor(bias)[o];
      for (int64_t i = 0; i < s.shape[1]; ++i) acc += x[r][i] * W[o * s.shape[1] + i];
      y[r][o] = acc;
    }
  return y;
}

Matrix layer_norm(const Matrix& x, const Weights& w, const std::string& weight, double eps) {
  Matrix y = x;
  for (auto& row : y) {
    double mean = 0, var = 0;
    for (double v : row) mean += v;
    mean /= row.size();
    for (double v : row) var += (v - mean) * (v - mean);
    var /= row.size();
    for (size_t i = 0; i < row.size(); ++i) row[i] = (row[i] - mean) / std::sqrt(var + eps) * at(w, weight, i);
  }
  return y;
}

Matrix rms_norm(const Matrix& x, const Weights& w, const std::string& weight, double eps) {
  Matrix y = x;
  for (auto& row : y) {
    double ms = 0;
    for (double v : row) ms += v * v;
    ms /= row.size();
    for (size_t i = 0; i < row.size(); ++i) row[i] = row[i] / std::sqrt(ms + eps) * at(w, weight, i);
  }
  return y;
}

void add(Matrix& x, const Matrix& y) {
  for (size_t r = 0; r < x.size(); ++r)
    for (size_t c = 0; c < x[r].size(); ++c) x[r][c] += y[r][c];
}

// Rotates q or k of one head at sequence position p, pairs (d, d + hd/2).
void rope(std::vector<double>& row, int offset, int hd, int p, double base) {
  for (int d = 0; d < hd / 2; ++d) {
    const double angle = p * std::pow(base, -2.0 * d / hd);
    const double a = row[offset + d], b = row[offset + d + hd / 2];
    row[offset + d] = a * std::cos(angle) - b * std::sin(angle);
    row[offset + d + hd / 2] = b * std::cos(angle) + a * std::sin(angle);
  }
}

Matrix attention(Matrix qkv, int d, int heads, bool with_rope, double rope_base) {
  const int L = static_cast<int>(qkv.size()), hd = d / heads;
  if (with_rope)
    for (int p = 0; p < L; ++p)
      for (int h = 0; h < heads; ++h) {
        rope(qkv[p], h * hd, hd, p, rope_base);
        rope(qkv[p], d + h * hd, hd, p, rope_base);
      }
  Matrix out(L, std::vector<double>(d, 0.0));
  for (int h = 0; h < heads; ++h)
    for (int i = 0; i < L; ++i) {
      std::vector<double> s(L);
      double mx = -1e300;
      for (int j = 0; j < L; ++j) {
        double dot = 0;
        for (int e = 0; e < hd; ++e) dot += qkv[i][h * hd + e] * qkv[j][d + h * hd + e];
        s[j] = dot / std::sqrt(static_cast<double>(hd));
        mx = std::max(mx, s[j]);
      }
      double sum = 0;
      for (double& v : s) sum += (v = std::exp(v - mx));
      for (int j = 0; j < L; ++j)
        for (int e = 0; e < hd; ++e) out[i][h * hd + e] += s[j] / sum * qkv[j][2 * d + h * hd + e];
    }
  return out;
}

void gelu(Matrix& x) {
  for (auto& row : x)
    for (double& v : row) v = 0.5 * v * (1.0 + std::erf(v / std::sqrt(2.0)));
}

void backbone(Matrix& x, const Weights& w) {
  const ModelConfig& c = w.config();
  for (int i = 0; i < c.backbone_layers; ++i) {
    const std::string p = "backbone." + std::to_string(i) + ".";
    Matrix a = attention(linear(layer_norm(x, w, p + "ln1.weight", c.ln_eps), w, p + "attn.qkv.weight"), c.d_model,
                         c.backbone_heads, false, 0);
    add(x, linear(a, w, p + "attn.proj.weight"));
    Matrix h = linear(layer_norm(x, w, p + "ln2.weight", c.ln_eps), w, p + "mlp.fc.weight");
    gelu(h);
    add(x, linear(h, w, p + "mlp.proj.weight"));
  }
}

}  // namespace

std::array<double, 5> fast_logits(const Weights& w, const std::vector<uint8_t>& tokens) {
  const ModelConfig& c = w.config();
  Matrix x(c.seq_len, std::vector<double>(c.d_model));
  for (int p = 0; p < c.seq_len; ++p)
    for (int e = 0; e < c.d_model; ++e) x[p][e] = at(w, "fast.tok_emb", tokens[p], e) + at(w, "fast.pos_emb", p, e);
  backbone(x, w);
  const Matrix last = layer_norm({x[255]}, w, "fast.ln_f.weight", c.ln_eps);
  std::array<double, 5> out{};
  for (int a = 0; a < 5; ++a)
    for (int e = 0; e < c.d_model; ++e) out[a] += last[0][e] * at(w, "fast.tok_emb", a, e);
  return out;
}

Matrix world_logits(const Weights& w, const std::vector<uint8_t>& tokens, const std::vector<float>& sre) {
  const ModelConfig& c = w.config();
  Matrix x(c.seq_len, std::vector<double>(c.d_model));
  for (int p = 0; p < c.seq_len; ++p)
    for (int e = 0; e < c.d_model; ++e) {
      double s = 0;
      if (p < 251) {
        s = at(w, "world.sre.bias", e);
        for (int f = 0; f < 3; ++f) s += sre[p * 3 + f] * at(w, "world.sre.weight", e, f);
      }
      x[p][e] = at(w, "world.tok_emb", tokens[p], e) + s;
    }
  backbone(x, w);
  for (int j = 0; j < c.world_layers; ++j) {
    const std::string p = "world." + std::to_string(j) + ".";
    Matrix a = attention(linear(rms_norm(x, w, p + "norm1.weight", c.rms_eps), w, p + "attn.qkv.weight",
                                p + "attn.qkv.bias"),
                         c.d_model, c.world_heads, true, c.rope_base);
    add(x, linear(a, w, p + "attn.proj.weight", p + "attn.proj.bias"));
    Matrix h = linear(rms_norm(x, w, p + "norm2.weight", c.rms_eps), w, p + "mlp.fc.weight", p + "mlp.fc.bias");
    gelu(h);
    add(x, linear(h, w, p + "mlp.proj.weight", p + "mlp.proj.bias"));
  }
  return linear(rms_norm(x, w, "world.norm_f.weight", c.rms_eps), w, "world.head.weight", "world.head.bias");
}

}  // namespace reference
