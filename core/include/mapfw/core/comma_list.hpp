#pragma once
// The one comma-list splitter of the project: command options (app/), trainer options
// (train/, which builds without the CLI library) and geographic boxes (osm/).
#include <string>
#include <vector>

namespace mapfw {

// The items of a comma list, in order: "a,b,c" -> {"a", "b", "c"}; spaces belong to the items.
// Every item must have text: an empty list ("") or an empty item (",a", "a,,b", "a,") throws
// std::invalid_argument naming `what` and the whole list, so a typo never silently drops an item.
std::vector<std::string> split_comma_list(const std::string& text, const std::string& what);

}  // namespace mapfw
