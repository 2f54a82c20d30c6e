#pragma once
// Errors for bad input: always name the source (file or field) and, where there
// is one, the line, so a user can fix the input without reading our code.
#include <stdexcept>
#include <string>

namespace mapfw {

class InputError : public std::runtime_error {
 public:
  InputError(const std::string& source, int line, const std::string& message)
      : std::runtime_error(format(source, line, message)), source_(source), line_(line) {}
  const std::string& source() const { return source_; }
  int line() const { return line_; }

 private:
  static std::string format(const std::string& source, int line, const std::string& message) {
    return line > 0 ? source + ":" + std::to_string(line) + ": " + message : source + ": " + message;
  }
  std::string source_;
  int line_;
};

}  // namespace mapfw
