# microplast-fade-study: the measured choice of the stress-dilatancy tip fade
# eta_fade (docs/models/stress_dilatancy.md); needs the driver and the
# parameter-file reader, not Google Benchmark.
if(TARGET microplast_point AND TARGET microplast_io)
  add_executable(microplast-fade-study fade_study.cpp)
  target_link_libraries(microplast-fade-study PRIVATE microplast_point microplast_io microplast_support)
  target_compile_definitions(microplast-fade-study PRIVATE MICROPLAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  microplast_set_warnings(microplast-fade-study)
endif()

# microplast-material-bench: microseconds per integration, per integrator,
# model, invariant set (plane strain / 3D), elastic and plastic steps.
if(NOT MICROPLAST_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)
add_executable(microplast-material-bench material_bench.cpp)
target_link_libraries(microplast-material-bench PRIVATE microplast_material benchmark::benchmark)
microplast_set_warnings(microplast-material-bench)
