mapfw_add_test(NAME test_tokens LABELS unit
  SOURCES test_vocab.cpp test_sre.cpp test_world_targets.cpp test_encoder.cpp test_roundtrip.cpp test_shard.cpp
          test_shard_hostile.cpp ../allocation_cap.cpp
  LIBS mapfw_tokens)
mapfw_add_test(NAME test_dataset LABELS unit SOURCES test_dataset.cpp LIBS mapfw_dataset)
if(TARGET mapfw)
  find_package(nlohmann_json 3 REQUIRED)
  mapfw_add_test(NAME test_tokens_cli LABELS e2e SOURCES test_cli.cpp LIBS mapfw_tokens nlohmann_json::nlohmann_json)
  add_dependencies(test_tokens_cli mapfw)
endif()
