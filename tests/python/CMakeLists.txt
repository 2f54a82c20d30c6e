# pytest suites of the mapfw Python module (python/, docs/python.md), run by CTest with the
# build tree's package on PYTHONPATH, one CTest test per file. Each checks a binding against
# the `mapfw` CLI on the same inputs, so the CLI is built first.
if(NOT TARGET mapfw_python OR NOT TARGET mapfw)
  return()
endif()
execute_process(COMMAND ${MAPFW_PYTHON_EXECUTABLE} -c "import pytest, numpy" RESULT_VARIABLE mapfw_pytest_missing
                OUTPUT_QUIET ERROR_QUIET)
if(mapfw_pytest_missing)
  message(STATUS "python tests: pytest or numpy missing for ${MAPFW_PYTHON_EXECUTABLE}, not added")
  return()
endif()

# mapfw_add_pytest(NAME name FILE test_x.py [LABELS l ...])
function(mapfw_add_pytest)
  cmake_parse_arguments(T "" "NAME;FILE" "LABELS" ${ARGN})
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  # No cache or bytecode written into the source tree.
  add_test(NAME ${T_NAME}
           COMMAND ${MAPFW_PYTHON_EXECUTABLE} -B -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${T_FILE})
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}"
    ENVIRONMENT "PYTHONPATH=${MAPFW_PYTHON_BUILD_DIR};PYTHONDONTWRITEBYTECODE=1;MAPFW_BINARY=$<TARGET_FILE:mapfw>;MAPFW_SHARED_DIR=${MAPFW_SHARED_DIR};MAPFW_BUILD_DIR=${PROJECT_BINARY_DIR}")
endfunction()

mapfw_add_pytest(NAME python_maps_test FILE test_maps.py)
mapfw_add_pytest(NAME python_env_test FILE test_env.py)
mapfw_add_pytest(NAME python_solve_test FILE test_solve.py)
mapfw_add_pytest(NAME python_tokens_test FILE test_tokens.py)
mapfw_add_pytest(NAME python_numpy_tokenizer_test FILE test_numpy_tokenizer.py)
mapfw_add_pytest(NAME python_interrupt_test FILE test_interrupt.py LABELS e2e)
mapfw_add_pytest(NAME python_model_test FILE test_model.py)
mapfw_add_pytest(NAME python_toolbox_test FILE test_toolbox.py)
mapfw_add_pytest(NAME python_service_test FILE test_service.py LABELS e2e)
mapfw_add_pytest(NAME python_install_test FILE test_install.py LABELS e2e)
