# train: the MAPF-World trainer on libtorch's C++ frontend (SPEC §5). Optional: built
# only where find_package(Torch) succeeds (Debian's libtorch-dev here; on a GPU machine
# the libtorch inside the installed PyTorch, see scripts/train-gpu.sh).
find_package(Torch QUIET)
if(NOT Torch_FOUND)
  message(STATUS "train: libtorch not found, the trainer (mapfw_train, mapfw train) is not built")
  return()
endif()
foreach(dep mapfw_model mapfw_dataset mapfw_tokens)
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
  src/stream_source.cpp
  src/options.cpp
  src/run_training.cpp)
target_include_directories(mapfw_train PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapfw_train PUBLIC mapfw_model mapfw_dataset mapfw_tokens mapfw_core ${TORCH_LIBRARIES})
# The app compiles `mapfw train` only when this target exists.
target_compile_definitions(mapfw_train INTERFACE MAPFW_HAVE_TRAIN=1)
if(MAPFW_TRAIN_AUTOCAST)
  set_source_files_properties(src/trainer.cpp PROPERTIES COMPILE_DEFINITIONS MAPFW_TRAIN_AUTOCAST=1)
endif()

# A trainer binary that needs no CLI11 or JSON library, for machines with nothing but a
# compiler, Eigen and PyTorch (the lean build, scripts/train-gpu.sh).
add_executable(mapfw-train tools/mapfw_train_main.cpp)
target_link_libraries(mapfw-train PRIVATE mapfw_train)
