#include "mapfw/model/precision.hpp"

#include <stdexcept>

#include "lowp_gemm.hpp"

namespace mapfw::model {

const char* precision_name(Precision p) {
  switch (p) {
    case Precision::Fp32: return "fp32";
    case Precision::Bf16: return "bf16";
    case Precision::Int8: return "int8";
  }
  return "?";
}

Precision parse_precision(std::string_view name) {
  for (Precision p : {Precision::Fp32, Precision::Bf16, Precision::Int8})
    if (name == precision_name(p)) return p;
  throw std::invalid_argument("unknown precision '" + std::string(name) + "' (expected fp32, bf16 or int8)");
}

bool cpu_supports(Precision p) {
  switch (p) {
    case Precision::Fp32: return true;
    case Precision::Bf16: return lowp::cpu_has_bf16();
    case Precision::Int8: return lowp::cpu_has_int8();
  }
  return false;
}

Precision available_precision(Precision p) { return cpu_supports(p) ? p : Precision::Fp32; }

}  // namespace mapfw::model
