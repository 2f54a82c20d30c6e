#pragma once
// One CSV field as the results tables write it (report's summary.csv and episodes.csv, the
// client's `mapfw results --csv`): in core, next to json_string, because writers of CSV sit in
// several layers and core must not pull in a CSV library.
#include <string>
#include <string_view>

namespace mapfw {

// `s` as it is when it holds no comma, double quote or newline; otherwise between double
// quotes with each quote doubled (RFC 4180): csv_field("a,b") == "\"a,b\"".
std::string csv_field(std::string_view s);

}  // namespace mapfw
