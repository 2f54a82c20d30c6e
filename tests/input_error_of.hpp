#pragma once
// The message of the mapfw::InputError that `f` throws, empty when it throws none
// (another exception propagates): for tests of readers that must refuse bad input
// with an error naming the file, line or field.
#include <string>

#include "mapfw/core/errors.hpp"

namespace mapfw::test {

template <class F>
std::string input_error_of(const F& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace mapfw::test
