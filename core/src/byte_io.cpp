// The out-of-line part of byte_io.hpp: what a read past the end throws.
#include "mapfw/core/byte_io.hpp"

#include <stdexcept>
#include <string>

namespace mapfw {

void ByteReader::overrun(uint64_t at, uint64_t n) const {
  if (overrun_) overrun_(at, n);
  // A format's handler that returns would let the read go on past the end.
  throw std::out_of_range("a read of " + std::to_string(n) + " bytes at offset " + std::to_string(at) +
                          " leaves the " + std::to_string(size_) + " bytes");
}

}  // namespace mapfw
