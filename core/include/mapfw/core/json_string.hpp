#pragma once
// A JSON string literal for hand-written JSON text (suite records, export and import
// metadata), in core because layers that write such text sit at every level and core must
// not pull in a JSON library. Quotes and backslashes are escaped and control characters
// written as \u00XX, so the text round-trips through any JSON reader and nothing is lost.
#include <string>
#include <string_view>

namespace mapfw {

// `s` between double quotes, escaped: json_string("a\"b") == "\"a\\\"b\"".
std::string json_string(std::string_view s);

}  // namespace mapfw
