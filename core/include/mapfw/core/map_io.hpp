#pragma once
// Map formats (SPEC §3): MovingAI `.map` and POGEMA ASCII maps inside `maps.yaml`
// files (name -> literal block). Parsers throw InputError naming file and line.
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "mapfw/core/map_spec.hpp"

namespace mapfw {

// MovingAI: `.`, `G`, `S` free; `@`, `O`, `T`, `W` blocked (W is impassable from terrain).
Grid parse_movingai_map(std::istream& in, const std::string& source);
Grid read_movingai_map(const std::string& path);
// Obstacles are written as `obstacle` (`@`; MovingAI's warehouse maps use `T`).
void write_movingai_map(const Grid& grid, std::ostream& out, char obstacle = '@');
void write_movingai_map(const Grid& grid, const std::string& path, char obstacle = '@');

// POGEMA ASCII: rows split on whitespace; `.` free, `#` obstacle, `@` start-only,
// `$` target-only, `!` in neither pool, a-z fixed starts, A-Z fixed targets.
// `first_line` is the line of the block inside its file, for error messages.
MapSpec parse_pogema_ascii(std::string_view text, const std::string& name, const std::string& source,
                           int first_line = 1);
std::string to_pogema_ascii(const MapSpec& map);

// maps.yaml: a mapping of map name to a literal block scalar (`|-` or `|`).
std::vector<MapSpec> parse_maps_yaml(std::istream& in, const std::string& source);
std::vector<MapSpec> read_maps_yaml(const std::string& path);
void write_maps_yaml(const std::vector<MapSpec>& maps, std::ostream& out);
void write_maps_yaml(const std::vector<MapSpec>& maps, const std::string& path);

// Loads every map a path names: a `.map` file (one map, named after the file
// stem) or a `maps.yaml`/`.yaml` file (all its maps).
std::vector<MapSpec> load_maps(const std::string& path);

}  // namespace mapfw
