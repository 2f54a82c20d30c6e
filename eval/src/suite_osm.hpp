#pragma once
// The `osm:` map source of a suite family: 60 x 60 maps made from an OSM extract
// by the osm layer (the paper's European-cities family, SPEC §7 and §9).
#include <string>
#include <vector>

#include "mapfw/core/map_spec.hpp"

namespace mapfw::eval::detail {

struct OsmSuiteSource {
  std::string path;              // .osm, .osm.bz2 or .osm.pbf
  int size = 60;                 // side of the maps the tiles are downsampled to
  int max_tiles = 0;             // 0: every tile the generator keeps
  std::string preset = "paper";  // paper | roads (docs/osm.md)
  std::string name;              // tiles are named <name>-tile_<ix>_<iy>
};

// `name` defaults to the file name without its .osm / .osm.pbf / .osm.bz2 ending.
// Throws InputError naming `where` when the extract yields no map.
std::vector<MapSpec> load_osm_maps(const OsmSuiteSource& source, const std::string& where);

}  // namespace mapfw::eval::detail
