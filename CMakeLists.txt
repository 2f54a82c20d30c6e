cmake_minimum_required(VERSION 3.25)
project(mapfw VERSION 0.1.0 LANGUAGES CXX)

# mapfw: learning-based multi-agent path finding (MAPF-World), see README.md and docs/.
# Layers (SPEC §2), each depending only on the ones listed before it:
#   core -> solvers -> tokens -> arrow -> model -> interop (checkpoints) -> train (optional, libtorch) -> osm (libosmium)
#   -> eval -> report -> proto/storage/server/worker/client (the service) -> embedded (coordinator + workers
#   in this process) -> app (the `mapfw` binary)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MAPFW_BUILD_TESTS "Build the GoogleTest suites" ON)
option(MAPFW_BUILD_BENCH "Build the Google Benchmark programs" ON)
# The "lean" build holds only the layers that need nothing but a C++20 compiler and
# Eigen (core, solvers, tokens, arrow, model): it is what an accelerator machine without a
# package registry can build.
option(MAPFW_LEAN "Build only the std/Eigen layers (no service, no app)" OFF)

# The sanitizer build (scripts/fuzz.sh, CI; docs/fuzzing.md): AddressSanitizer and
# UndefinedBehaviorSanitizer in every layer, any report fatal. MAPFW_FUZZ adds
# libFuzzer's coverage instrumentation everywhere and the fuzz targets (clang only).
option(MAPFW_SANITIZE "Build with ASan + UBSan (every finding aborts)" OFF)
option(MAPFW_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; implies MAPFW_SANITIZE)" OFF)
if(MAPFW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MAPFW_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
  endif()
  set(MAPFW_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(MAPFW_SANITIZE)
  set(mapfw_sanitize_flags -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options(${mapfw_sanitize_flags})
  add_link_options(${mapfw_sanitize_flags})
endif()

find_package(Threads REQUIRED)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# Every layer folder with a CMakeLists.txt is added in dependency order.
set(MAPFW_LAYERS core solvers tokens arrow model interop train osm eval report proto storage server worker client embedded app)
if(MAPFW_LEAN)
  set(MAPFW_LAYERS core solvers tokens arrow model interop train)
endif()
foreach(layer IN LISTS MAPFW_LAYERS)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt")
    add_subdirectory(${layer})
  endif()
endforeach()

# The `mapfw` Python module over the layers (docs/python.md), when pybind11 is found.
add_subdirectory(python)

if(MAPFW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MAPFW_BUILD_BENCH AND NOT MAPFW_LEAN)
  add_subdirectory(bench)
endif()
