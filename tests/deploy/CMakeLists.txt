# The deployment check (scripts/deploy-check.sh, docs/deploy.md): docker-compose.yml run for
# real in containers (podman or Docker), with this build's mapfw binary in the image. Label
# `deploy`: scripts/setup.sh test runs it alone, after the other tests. Exit 77 means the
# machine has no container engine and reads as skipped.
find_program(MAPFW_BASH bash REQUIRED)
add_test(NAME deploy_check
  COMMAND ${MAPFW_BASH} ${PROJECT_SOURCE_DIR}/scripts/deploy-check.sh --mapfw $<TARGET_FILE:mapfw>)
set_tests_properties(deploy_check PROPERTIES LABELS deploy SKIP_RETURN_CODE 77 TIMEOUT 2400 RUN_SERIAL TRUE)
