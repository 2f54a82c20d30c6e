#pragma once
// `--precision fp32|bf16|int8`, the same option on every command that runs a model
// (eval, model forward, dataset ddg, render): the arithmetic of the engine's matrix
// products (docs/model.md, "Precision"). Default fp32, the reference.
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "mapfw/model/precision.hpp"

namespace mapfw::app {

inline CLI::Option* add_precision_option(CLI::App* cmd, std::string& value) {
  value = model::precision_name(model::kDefaultPrecision);
  return cmd
      ->add_option("--precision", value,
                   "matrix products in fp32 (the reference), bf16 (fp32 accumulation) or int8 (per-channel scales); "
                   "bf16 needs AVX512_BF16 and int8 AVX512_VNNI, else fp32 runs (a note says so)")
      ->check(CLI::IsMember({"fp32", "bf16", "int8"}))
      ->capture_default_str();
}

// The option's value; a note on stderr where this CPU lacks its instructions and fp32 runs.
inline model::Precision precision_of(const std::string& value) {
  const model::Precision p = model::parse_precision(value);
  if (model::available_precision(p) != p)
    std::cerr << "note: --precision " << value << ": this CPU lacks the instructions (" << (p == model::Precision::Bf16 ? "AVX512_BF16" : "AVX512_VNNI")
              << "), the model runs in fp32\n";
  return p;
}

}  // namespace mapfw::app
