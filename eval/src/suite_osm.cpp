#include "suite_osm.hpp"

#include "mapfw/core/errors.hpp"
#if defined(MAPFW_OSM_AVAILABLE)
#include "mapfw/osm/dataset.hpp"
#endif

namespace mapfw::eval::detail {

std::vector<MapSpec> load_osm_maps(const OsmSuiteSource& source, const std::string& where) {
#if defined(MAPFW_OSM_AVAILABLE)
  const osm::GenerateOptions options = osm::GenerateOptions::for_preset(osm::parse_preset(source.preset));
  auto maps = osm::european_suite_maps(source.path, options, source.size, source.max_tiles);
  if (maps.empty()) throw InputError(where, 0, "'" + source.path + "' gave no tile that passes the map filter");
  return maps;
#else
  throw InputError(where, 0, "this build has no osm layer (libosmium); cannot read '" + source.path + "'");
#endif
}

}  // namespace mapfw::eval::detail
