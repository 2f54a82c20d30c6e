# Checkpoint import/export against PyTorch reference networks (tests/interop/torch_reference.py,
# run by /usr/bin/python3 with Debian's python3-torch).
mapfw_add_test(NAME interop_checkpoint_test LABELS e2e SOURCES checkpoint_test.cpp LIBS mapfw_interop mapfw_model)
mapfw_add_test(NAME interop_identity_test LABELS unit SOURCES identity_test.cpp LIBS mapfw_interop mapfw_model)
mapfw_add_test(NAME interop_format_test LABELS unit SOURCES format_test.cpp LIBS mapfw_interop mapfw_model)
if(TARGET mapfw)
  find_package(nlohmann_json 3 REQUIRED)
  mapfw_add_test(NAME interop_cli_test LABELS e2e SOURCES cli_test.cpp LIBS mapfw_interop mapfw_model nlohmann_json::nlohmann_json)
  add_dependencies(interop_cli_test mapfw)
endif()
mapfw_add_test(NAME interop_hostile_test LABELS unit SOURCES hostile_test.cpp ../allocation_cap.cpp LIBS mapfw_interop mapfw_model)
