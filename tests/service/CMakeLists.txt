# The service: storage state machine, job specs, gRPC over loopback, real
# `mapfw serve` / `mapfw work` processes, faults, deploy files.
if(NOT TARGET mapfw_client)
  return()
endif()
mapfw_add_test(NAME service_unit_test LABELS unit
  SOURCES storage_test.cpp job_spec_test.cpp results_table_test.cpp
  LIBS mapfw_storage mapfw_client)
