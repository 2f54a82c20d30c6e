mapfw_add_test(NAME test_tokens_vocab LABELS unit
  SOURCES test_vocab.cpp test_sre.cpp test_world_targets.cpp
  LIBS mapfw_tokens)
