# model: weight file, Eigen inference engine, Fast/Slow/Thinking policies (SPEC §5).
# Needs only a C++20 compiler and Eigen's headers; Eigen stays out of the public headers.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
option(MAPFW_NATIVE "Compile the inference engine for the build machine's CPU (-march=native)" ON)

file(GLOB MAPFW_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(mapfw_model STATIC ${MAPFW_MODEL_SOURCES})
target_include_directories(mapfw_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The policies read observations, SRE inputs and world-model regions through the tokens layer;
# the collision shield (+shield) plans its joint move with the solvers layer's PIBT step.
target_link_libraries(mapfw_model PUBLIC mapfw_tokens mapfw_solvers mapfw_core PRIVATE Eigen3::Eigen Threads::Threads)
# Eigen's matrix products keep their packing buffers on the stack up to this size
# instead of calling malloc on every product (the engine allocates nothing per step).
target_compile_definitions(mapfw_model PRIVATE EIGEN_STACK_ALLOCATION_LIMIT=1048576 EIGEN_DONT_PARALLELIZE)
if(MAPFW_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native MAPFW_HAS_MARCH_NATIVE)
  if(MAPFW_HAS_MARCH_NATIVE)
    # GCC 12 warns inside Eigen's AVX-512 kernels; the warnings are not about our code.
    target_compile_options(mapfw_model PRIVATE -march=native -Wno-maybe-uninitialized)
  endif()
endif()
