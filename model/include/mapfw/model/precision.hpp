#pragma once
// The arithmetic the engine's matrix products run in (docs/model.md, "Precision").
// fp32 is the reference; bf16 rounds weights and activations to bfloat16 and
// accumulates in fp32; int8 quantizes weights per output channel and activations
// per row, accumulating in int32. Softmax, the norms and GELU are fp32 in all three.
#include <cstdint>
#include <string>
#include <string_view>

namespace mapfw::model {

enum class Precision : uint8_t { Fp32, Bf16, Int8 };

inline constexpr Precision kDefaultPrecision = Precision::Fp32;

// "fp32", "bf16", "int8".
const char* precision_name(Precision p);
// Throws std::invalid_argument naming the value and the choices.
Precision parse_precision(std::string_view name);
// Whether this CPU has the instructions (CPUID): AVX512_BF16 for bf16, AVX512_VNNI for int8.
bool cpu_supports(Precision p);
// What an engine asked for `p` runs: `p`, or fp32 where the CPU lacks its instructions.
Precision available_precision(Precision p);

}  // namespace mapfw::model
