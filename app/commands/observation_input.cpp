#include "observation_input.hpp"

#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "mapfw/core/errors.hpp"
#include "mapfw/core/foreign_text.hpp"
#include "mapfw/core/line_reader.hpp"
#include "mapfw/interop/token_lines.hpp"

namespace mapfw::app {

namespace {

// One `mapfw tokens --json` line's 256 ids, appended to `out`.
void parse_json_line(const std::string& line, const std::string& name, int number, int vocab, std::vector<uint8_t>& out) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(line);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is where the parser stopped (1-based), as the token lines' columns are.
    throw InputError(name, number, "column " + std::to_string(e.byte) + ": not JSON (a line starting with '{' is read as the "
                                   "output of `mapfw tokens --json`)");
  }
  if (!j.is_object()) throw InputError(name, number, "not a JSON object");
  const auto tokens = j.find("tokens");
  if (tokens == j.end() || !tokens->is_array())
    throw InputError(name, number, "no \"tokens\" array (the output of `mapfw tokens --json` has one)");
  if (tokens->size() != 256)
    throw InputError(name, number, "\"tokens\" holds " + std::to_string(tokens->size()) + " ids, expected 256");
  for (size_t k = 0; k < tokens->size(); ++k) {
    const auto& t = (*tokens)[k];
    if (!t.is_number_unsigned() || t.get<uint64_t>() >= static_cast<uint64_t>(vocab))
      throw InputError(name, number, "\"tokens\"[" + std::to_string(k) + "] " + foreign_text(t.dump(), 16) +
                                         " is not an id in 0.." + std::to_string(vocab - 1));
    out.push_back(static_cast<uint8_t>(t.get<uint64_t>()));
  }
}

}  // namespace

std::vector<uint8_t> read_observations(const std::string& path, int vocab) {
  const bool from_stdin = path == "-";
  const std::string name = from_stdin ? "stdin" : path;
  std::ifstream file;
  if (!from_stdin) {
    file.open(path, std::ios::binary);
    if (!file) throw InputError(name, 0, "cannot open");
  }
  std::istream& in = from_stdin ? std::cin : file;
  std::vector<uint8_t> out;
  std::string line;
  int number = 0;
  while (read_line_capped(in, line, interop::kMaxObservationLineBytes, name, number + 1)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // a file written on Windows
    const size_t first = line.find_first_not_of(" \t");
    if (first != std::string::npos && line[first] == '{')
      parse_json_line(line, name, number, vocab, out);
    else
      interop::parse_token_line(line, name, number, vocab, out);
  }
  if (out.empty()) throw InputError(name, 0, "no observations");
  return out;
}

}  // namespace mapfw::app
