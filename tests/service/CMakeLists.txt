# The service: storage state machine, job specs, gRPC over loopback, real
# `mapfw serve` / `mapfw work` processes, faults, deploy files. Tests that include
# service_test_util.hpp (its fixture is a coordinator that runs shards in process) link
# mapfw_server and mapfw_worker; the client library links neither.
if(NOT TARGET mapfw_client)
  return()
endif()
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
mapfw_add_test(NAME service_unit_test LABELS unit
  SOURCES storage_test.cpp store_counts_test.cpp store_readers_test.cpp store_models_test.cpp job_spec_test.cpp job_spec_limits_test.cpp
    solver_names_test.cpp results_table_test.cpp
    episode_row_test.cpp worker_parts_test.cpp ../allocation_cap.cpp
  LIBS mapfw_storage mapfw_client mapfw_server mapfw_worker mapfw_proto_results mapfw_report nlohmann_json::nlohmann_json)
mapfw_add_test(NAME service_rpc_test LABELS e2e
  SOURCES rpc_test.cpp rpc_limits_test.cpp worker_distrust_test.cpp token_holder_test.cpp
  LIBS mapfw_client mapfw_worker mapfw_server)
mapfw_add_test(NAME service_process_test LABELS e2e fault
  SOURCES process_test.cpp disk_full_test.cpp
  LIBS mapfw_client mapfw_embedded mapfw_server mapfw_storage mapfw_worker nlohmann_json::nlohmann_json)
# The process tests run the real binary.
add_dependencies(service_process_test mapfw)
mapfw_add_test(NAME service_deploy_test LABELS unit
  SOURCES deploy_test.cpp
  LIBS mapfw_client mapfw_server mapfw_worker yaml-cpp nlohmann_json::nlohmann_json)
mapfw_add_test(NAME service_eval_test LABELS e2e
  SOURCES eval_service_test.cpp
  LIBS mapfw_client mapfw_server mapfw_worker nlohmann_json::nlohmann_json)
add_dependencies(service_eval_test mapfw)
mapfw_add_test(NAME service_datagen_test LABELS e2e
  SOURCES datagen_service_test.cpp
  LIBS mapfw_client mapfw_server mapfw_storage mapfw_expert_data nlohmann_json::nlohmann_json)
add_dependencies(service_datagen_test mapfw)
mapfw_add_test(NAME service_health_test LABELS e2e
  SOURCES health_test.cpp
  LIBS mapfw_client mapfw_server mapfw_worker)
add_dependencies(service_health_test mapfw)
# deploy/k8s rendered and checked; the containers' command lines run for real.
mapfw_add_test(NAME service_k8s_test LABELS e2e
  SOURCES k8s_test.cpp
  LIBS yaml-cpp)
add_dependencies(service_k8s_test mapfw)
# A short soak under faults: `mapfw bench soak` with kills and coordinator restarts.
# Label `long`: run by CI (and MAPFW_LONG_CHECKS=1), not by every local test run.
mapfw_add_test(NAME service_soak_test LABELS fault long
  SOURCES soak_test.cpp
  LIBS mapfw_storage mapfw_proto nlohmann_json::nlohmann_json)
add_dependencies(service_soak_test mapfw)
