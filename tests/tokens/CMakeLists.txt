mapfw_add_test(NAME test_tokens LABELS unit
  SOURCES test_vocab.cpp test_sre.cpp test_world_targets.cpp test_encoder.cpp test_roundtrip.cpp test_shard.cpp
  LIBS mapfw_tokens)
if(TARGET mapfw_dataset)
  mapfw_add_test(NAME test_dataset LABELS unit SOURCES test_dataset.cpp LIBS mapfw_dataset)
endif()
