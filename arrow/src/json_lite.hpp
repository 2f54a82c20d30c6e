#pragma once
// A small strict JSON reader (RFC 8259 values: numbers in its grammar, finite as a double,
// with their literal kept; strings valid UTF-8, no lone surrogates; no key twice in one
// object) and a string
// escaper, for the manifests of Arrow datasets: this layer builds with nothing
// but C++20, so no JSON library is at hand on a bare trainer machine.
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace mapfw::arrow::json {

struct Value {
  enum class Type { Null, Bool, Number, String, Array, Object } type = Type::Null;
  bool boolean = false;
  double number = 0;
  std::string text;      // Number: the literal as written (for exact integers, e.g. row counts)
  bool integer = false;  // Number: written without fraction or exponent
  std::string string;
  std::vector<Value> array;
  std::map<std::string, Value> object;
  const Value* find(const std::string& key) const {
    const auto it = object.find(key);
    return it == object.end() ? nullptr : &it->second;
  }
};

// Parses a whole document; throws mapfw::InputError(source, line, message).
Value parse(const std::string& text, const std::string& source);

}  // namespace mapfw::arrow::json
