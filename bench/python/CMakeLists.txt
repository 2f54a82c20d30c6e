# bench/python: the Python module's costs against the same work in C++ (bench_python.py runs
# mapfw-bench-python-baseline and prints both, their difference and ratio; docs/python.md).
if(NOT TARGET mapfw_python)
  return()
endif()
add_executable(mapfw-bench-python-baseline python_baseline.cpp)
target_link_libraries(mapfw-bench-python-baseline PRIVATE mapfw_core mapfw_solvers mapfw_tokens mapfw_model)
add_dependencies(mapfw-bench-python-baseline mapfw_python)
