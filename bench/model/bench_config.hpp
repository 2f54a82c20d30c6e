#pragma once
// The network a model benchmark runs: MAPFW_BENCH_CONFIG names one of our presets
// (tiny, small, base) or one of MAPF-GPT's published shapes as a fast-only model
// (gpt-2m 5/5/160, gpt-6m 8/8/256, gpt-85m 12/12/768; reference/mapf-gpt.md §3.2).
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "mapfw/model/config.hpp"

namespace mapfw::bench {

inline model::ModelConfig bench_config() {
  const char* env = std::getenv("MAPFW_BENCH_CONFIG");
  const std::string name = env ? env : "small";
  auto gpt = [](int layers, int heads, int d) {
    model::ModelConfig c = model::ModelConfig::small().fast_only();
    c.backbone_layers = layers;
    c.backbone_heads = heads;
    c.d_model = d;
    return c;
  };
  if (name == "gpt-2m") return gpt(5, 5, 160);
  if (name == "gpt-6m") return gpt(8, 8, 256);
  if (name == "gpt-85m") return gpt(12, 12, 768);
  return model::ModelConfig::preset(name);
}

}  // namespace mapfw::bench
