# train: the MAPF-World trainer on libtorch's C++ frontend (SPEC §5). Optional: built
# only where find_package(Torch) succeeds (Debian's libtorch-dev here; on a GPU machine
# the libtorch inside the installed PyTorch, see scripts/train-gpu.sh).
set(MAPFW_TORCH_PYTHON_DIR "" CACHE PATH
    "torch package folder of an installed PyTorch, linked directly (when its CMake config needs a CUDA toolkit)")
if(MAPFW_TORCH_PYTHON_DIR)
  # The wheel's headers and shared libraries, without PyTorch's CMake config. libtorch_cuda
  # registers the CUDA backend from static initialisers, so it is linked even though no
  # symbol of it is referenced (--no-as-needed).
  file(GLOB mapfw_torch_libs ${MAPFW_TORCH_PYTHON_DIR}/lib/libtorch.so ${MAPFW_TORCH_PYTHON_DIR}/lib/libtorch_cpu.so
       ${MAPFW_TORCH_PYTHON_DIR}/lib/libtorch_cuda*.so ${MAPFW_TORCH_PYTHON_DIR}/lib/libc10.so
       ${MAPFW_TORCH_PYTHON_DIR}/lib/libc10_cuda.so)
  if(NOT mapfw_torch_libs)
    message(FATAL_ERROR "MAPFW_TORCH_PYTHON_DIR=${MAPFW_TORCH_PYTHON_DIR} holds no lib/libtorch*.so")
  endif()
  add_library(mapfw_torch INTERFACE)
  target_include_directories(mapfw_torch SYSTEM INTERFACE ${MAPFW_TORCH_PYTHON_DIR}/include
                             ${MAPFW_TORCH_PYTHON_DIR}/include/torch/csrc/api/include)
  target_link_libraries(mapfw_torch INTERFACE "-Wl,--no-as-needed" ${mapfw_torch_libs} "-Wl,--as-needed")
  set(TORCH_LIBRARIES mapfw_torch)
  set(Torch_FOUND TRUE)
  set(Torch_VERSION "from ${MAPFW_TORCH_PYTHON_DIR}")
else()
  find_package(Torch QUIET)
  if(Torch_FOUND)
    # Torch's imported targets are local to this folder; the app and the tests link
    # mapfw_train from other folders, so they must see them too.
    get_property(mapfw_torch_targets DIRECTORY PROPERTY IMPORTED_TARGETS)
    foreach(t IN LISTS mapfw_torch_targets)
      set_property(TARGET ${t} PROPERTY IMPORTED_GLOBAL TRUE)
    endforeach()
  endif()
endif()
if(NOT Torch_FOUND)
  message(STATUS "train: libtorch not found, the trainer (mapfw_train, mapfw train) is not built")
  return()
endif()
foreach(dep mapfw_model mapfw_tokens mapfw_arrow)
  if(NOT TARGET ${dep})
    message(STATUS "train: ${dep} is not part of this build, the trainer is not built")
    return()
  endif()
endforeach()
message(STATUS "train: libtorch ${Torch_VERSION} found, building mapfw_train")

option(MAPFW_TRAIN_AUTOCAST "bf16 autocast on CUDA devices (needs a CUDA-enabled libtorch)" ON)

# Few translation units include torch's headers (they dominate the build time):
# net, objective, weight transfer, trainer. The rest is plain C++.
add_library(mapfw_train STATIC
  src/net.cpp
  src/objective.cpp
  src/weight_transfer.cpp
  src/trainer.cpp
  src/rows.cpp
  src/host_batch.cpp
  src/shard_source.cpp
  src/row_files.cpp
  src/options.cpp
  src/run_training.cpp
  src/bench.cpp
  src/softmax_kernels.cpp
  src/attention_kernels.cpp
  src/gelu_kernels.cpp
  src/run_files.cpp)
target_include_directories(mapfw_train PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapfw_train PUBLIC mapfw_model mapfw_arrow mapfw_tokens mapfw_core ${TORCH_LIBRARIES})
# The trainer's own kernels (softmax, bf16 attention, bf16 GELU: Eigen, AVX512_BF16 intrinsics),
# compiled for the build machine's CPU like the engine (MAPFW_NATIVE, model/CMakeLists.txt), so
# that exp and erf run on the widest vectors and the attention on the bf16 dot products.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
target_link_libraries(mapfw_train PRIVATE Eigen3::Eigen)
if(MAPFW_NATIVE AND MAPFW_HAS_MARCH_NATIVE)
  set_source_files_properties(src/softmax_kernels.cpp src/attention_kernels.cpp src/gelu_kernels.cpp PROPERTIES COMPILE_OPTIONS "-march=native;-Wno-maybe-uninitialized")
endif()
# The online expert stream: LaCAM* rows (mapfw_expert_data = tokens + solvers).
target_sources(mapfw_train PRIVATE src/stream_source.cpp)
target_link_libraries(mapfw_train PUBLIC mapfw_expert_data)
if(MAPFW_TRAIN_AUTOCAST)
  set_source_files_properties(src/trainer.cpp PROPERTIES COMPILE_DEFINITIONS MAPFW_TRAIN_AUTOCAST=1)
endif()

# A trainer binary that needs no CLI11 or JSON library, for machines with nothing but a
# compiler, Eigen and PyTorch (the lean build, scripts/train-gpu.sh).
add_executable(mapfw-train tools/mapfw_train_main.cpp)
target_link_libraries(mapfw-train PRIVATE mapfw_train)
