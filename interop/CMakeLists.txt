# interop: PyTorch checkpoints in and out (docs/interop.md). A reader and writer of
# the torch.save format of our own (ZIP with STORED entries + the pickle subset torch
# uses), so `mapfw`, the service and the lean build read checkpoints without Python
# or libtorch. C++20 std + the model layer's weight file only.
file(GLOB MAPFW_INTEROP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_interop STATIC ${MAPFW_INTEROP_SOURCES})
target_include_directories(mapfw_interop PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mapfw_interop PUBLIC mapfw_model mapfw_core)
