mapfw_add_test(NAME test_tokens LABELS unit
  SOURCES vocab_test.cpp sre_test.cpp world_targets_test.cpp encoder_test.cpp roundtrip_test.cpp shard_test.cpp
          shard_hostile_test.cpp ../allocation_cap.cpp
  LIBS mapfw_tokens)
mapfw_add_test(NAME test_expert_data LABELS unit SOURCES expert_data_test.cpp LIBS mapfw_expert_data)
if(TARGET mapfw)
  find_package(nlohmann_json 3 REQUIRED)
  mapfw_add_test(NAME test_tokens_cli LABELS e2e SOURCES cli_test.cpp LIBS mapfw_tokens nlohmann_json::nlohmann_json)
  add_dependencies(test_tokens_cli mapfw)
endif()
