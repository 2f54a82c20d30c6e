# Tests of the OSM map generator (osm/). Real OSM files are read from
# ${MAPFW_SHARED_DIR}/data/osm (ODbL, never copied into the repository).
mapfw_add_test(NAME osm_rules_test LABELS unit
  SOURCES tag_rules_test.cpp raster_test.cpp morphology_test.cpp downsample_test.cpp
  LIBS mapfw_osm)
find_package(BZip2 REQUIRED)  # the test writes a .osm.bz2 to read back
mapfw_add_test(NAME osm_data_test LABELS unit
  SOURCES small_files_test.cpp helsinki_test.cpp errors_test.cpp
  LIBS mapfw_osm BZip2::BZip2)
# Generated maps must be usable: the simulator loads them and LaCAM* solves them.
mapfw_add_test(NAME osm_solve_test LABELS unit SOURCES solve_generated_test.cpp LIBS mapfw_osm mapfw_solvers)
# The command itself, as a user runs it (real process, real files).
if(TARGET mapfw)
  mapfw_add_test(NAME osm_cli_test LABELS e2e SOURCES cli_test.cpp LIBS mapfw_osm)
  add_dependencies(osm_cli_test mapfw)
endif()
# Crafted hostile files, under the tests' allocation cap.
mapfw_add_test(NAME osm_hostile_test LABELS unit SOURCES hostile_test.cpp ../allocation_cap.cpp LIBS mapfw_osm)
