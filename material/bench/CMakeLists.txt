# microplast-material-bench: microseconds per integration, per integrator,
# model, invariant set (plane strain / 3D), elastic and plastic steps.
if(NOT MICROPLAST_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)
add_executable(microplast-material-bench material_bench.cpp)
target_link_libraries(microplast-material-bench PRIVATE microplast_material benchmark::benchmark)
microplast_set_warnings(microplast-material-bench)
