#pragma once
// Bytes that came from outside (a file, a request), shown in an error message. A hostile
// name may hold control characters, invalid UTF-8 or megabytes: the message must neither
// carry them to a terminal or log as they are nor grow with them. In core because every
// reader of outside input, at every layer, names what it refuses.
#include <cstddef>
#include <string>
#include <string_view>

namespace mapfw {

// `bytes` between single quotes: printable ASCII as it is, a quote or backslash
// escaped, every other byte as \xNN; at most `max_bytes` of the input shown, the rest
// summarised: foreign_text("a\nb") == "'a\\x0ab'", a 1 MB name gives
// "'xxxx...'... (1048576 bytes)". The result is at most about 4 * max_bytes + 32 bytes.
std::string foreign_text(std::string_view bytes, size_t max_bytes = 64);

// A name as a message shows it without quotes when it is plain: printable ASCII of at most
// `max_bytes` as it is ("transformer.wte.weight"), anything else as foreign_text.
std::string shown_name(std::string_view name, size_t max_bytes = 64);

}  // namespace mapfw
