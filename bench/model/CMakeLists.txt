find_package(Eigen3 3.3 REQUIRED NO_MODULE)
mapfw_add_bench(NAME model_bench SOURCES model_bench.cpp LIBS mapfw_model Eigen3::Eigen Threads::Threads)
# bf16 and int8 against fp32 on real observations (shards from `mapfw dataset gen`).
mapfw_add_bench(NAME model_precision_quality SOURCES precision_quality.cpp LIBS mapfw_model)
# Same code generation as the engine, so the plain-GEMM baseline is a fair yardstick.
if(MAPFW_NATIVE AND MAPFW_HAS_MARCH_NATIVE)
  target_compile_options(model_bench PRIVATE -march=native -Wno-maybe-uninitialized)
endif()
target_compile_definitions(model_bench PRIVATE EIGEN_STACK_ALLOCATION_LIMIT=1048576 EIGEN_DONT_PARALLELIZE)
# The libtorch comparison (the same weights through the trainer's torch network): built
# wherever the trainer is (libtorch found); -DMAPFW_TORCH_BENCH=OFF skips its one torch
# translation unit on a small machine.
option(MAPFW_TORCH_BENCH "Build model_torch_bench where the trainer (mapfw_train, libtorch) is built" ON)
if(MAPFW_TORCH_BENCH AND TARGET mapfw_train)
  mapfw_add_bench(NAME model_torch_bench SOURCES torch_compare_bench.cpp LIBS mapfw_train mapfw_model)
endif()
