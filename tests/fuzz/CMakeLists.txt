# Fuzz targets, one per parser (docs/fuzzing.md). Every build makes a replay
# program per target and a `unit` test running it over the target's seed corpus
# and crash regressions (corpus/<target>/). The sanitizer build of
# scripts/fuzz.sh (clang, -DMAPFW_FUZZ=ON: ASan + UBSan and libFuzzer's coverage
# in every layer) also makes the libFuzzer programs themselves (fuzz_<target>).
if(NOT TARGET mapfw_eval OR NOT TARGET mapfw_proto OR NOT TARGET mapfw_osm)
  return()  # the lean build: no app helpers, no service, no OSM
endif()
find_package(CLI11 CONFIG REQUIRED)

# mapfw_add_fuzzer(NAME target SOURCE file.cpp LIBS lib ...): fuzz_<target> (libFuzzer
# builds only) and fuzz_<target>_replay with its test.
function(mapfw_add_fuzzer)
  cmake_parse_arguments(F "" "NAME;SOURCE" "LIBS;EXTRA" ${ARGN})
  set(programs fuzz_${F_NAME}_replay)
  add_executable(fuzz_${F_NAME}_replay ${F_SOURCE} replay_main.cpp ${F_EXTRA})
  if(MAPFW_FUZZ)
    list(APPEND programs fuzz_${F_NAME})
    add_executable(fuzz_${F_NAME} ${F_SOURCE} ${F_EXTRA})
    target_link_options(fuzz_${F_NAME} PRIVATE -fsanitize=fuzzer)
    set_property(GLOBAL APPEND PROPERTY MAPFW_FUZZERS fuzz_${F_NAME})
  endif()
  foreach(p IN LISTS programs)
    target_link_libraries(${p} PRIVATE ${F_LIBS})
    target_include_directories(${p} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/app)
  endforeach()
  add_test(NAME fuzz_corpus_${F_NAME}
           COMMAND fuzz_${F_NAME}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${F_NAME})
  set_tests_properties(fuzz_corpus_${F_NAME} PROPERTIES LABELS unit)
endfunction()

mapfw_add_fuzzer(NAME map SOURCE fuzz_map.cpp LIBS mapfw_core)
mapfw_add_fuzzer(NAME scen SOURCE fuzz_scen.cpp LIBS mapfw_core)
mapfw_add_fuzzer(NAME maps_yaml SOURCE fuzz_maps_yaml.cpp LIBS mapfw_core)
mapfw_add_fuzzer(NAME suite SOURCE fuzz_suite.cpp LIBS mapfw_eval)
mapfw_add_fuzzer(NAME pogema_config SOURCE fuzz_suite.cpp LIBS mapfw_eval)
mapfw_add_fuzzer(NAME plan SOURCE fuzz_plan.cpp LIBS mapfw_core)
# The action-file reader lives in the app's helpers: compiled in, as the app does.
mapfw_add_fuzzer(NAME actions SOURCE fuzz_actions.cpp LIBS mapfw_core CLI11::CLI11
                 EXTRA ${PROJECT_SOURCE_DIR}/app/cli_util.cpp)
mapfw_add_fuzzer(NAME weights SOURCE fuzz_weights.cpp LIBS mapfw_model)
mapfw_add_fuzzer(NAME shard SOURCE fuzz_shard.cpp LIBS mapfw_tokens)
mapfw_add_fuzzer(NAME job_spec SOURCE fuzz_job_spec.cpp LIBS mapfw_proto mapfw_eval)
mapfw_add_fuzzer(NAME osm SOURCE fuzz_osm.cpp LIBS mapfw_osm)
mapfw_add_fuzzer(NAME torch_zip SOURCE fuzz_torch_zip.cpp LIBS mapfw_interop mapfw_model)
mapfw_add_fuzzer(NAME pickle SOURCE fuzz_pickle.cpp LIBS mapfw_interop)
mapfw_add_fuzzer(NAME arrow SOURCE fuzz_arrow.cpp LIBS mapfw_arrow)
mapfw_add_fuzzer(NAME manifest SOURCE fuzz_manifest.cpp LIBS mapfw_arrow)
mapfw_add_fuzzer(NAME token_lines SOURCE fuzz_token_lines.cpp LIBS mapfw_interop)

get_property(fuzzers GLOBAL PROPERTY MAPFW_FUZZERS)
if(fuzzers)
  add_custom_target(fuzzers DEPENDS ${fuzzers})
endif()
