#include "suite_osm.hpp"

#include <filesystem>

#include "mapfw/core/errors.hpp"
#include "mapfw/osm/map_set.hpp"

namespace mapfw::eval::detail {

namespace {

// "helsinki.osm.pbf" -> "helsinki"
std::string extract_name(const std::string& path) {
  std::string name = std::filesystem::path(path).filename().string();
  for (const char* ending : {".osm.pbf", ".osm.bz2", ".osm", ".pbf"})
    if (name.size() > std::string(ending).size() && name.ends_with(ending)) return name.substr(0, name.size() - std::string(ending).size());
  return name;
}

}  // namespace

std::vector<MapSpec> load_osm_maps(const OsmSuiteSource& source, const std::string& where) {
  const std::string name = source.name.empty() ? extract_name(source.path) : source.name;
  osm::GenerateOptions options = osm::GenerateOptions::for_preset(osm::parse_preset(source.preset));
  options.name = name;
  auto maps = osm::european_suite_maps(source.path, options, source.size, source.max_tiles);
  if (maps.empty()) throw InputError(where, 0, "'" + source.path + "' gave no tile that passes the map filter");
  return maps;
}

}  // namespace mapfw::eval::detail
