# microplast_dem: the embedded 2D DEM (issue 3). Contact kernels
# (contact_law.hpp), particles + neighbour list + integrator + walls
# (simulation.*), packings (packing.*), scenario stages, servo and outputs
# (scenario.*, output.*). Programs: microplast-dem, microplast-dem-bench.
add_library(microplast_dem STATIC
  src/simulation.cpp
  src/packing.cpp
  src/scenario.cpp
  src/output.cpp)
add_library(microplast::dem ALIAS microplast_dem)
target_include_directories(microplast_dem PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(microplast_dem PUBLIC microplast_support nlohmann_json::nlohmann_json)
# Threads: the DEM's own thread team (simulation.cpp, persistent workers instead of an
# OpenMP parallel region per step; docs/dem_speed.md). OpenMP stays linked for the other
# users of this target; the DEM itself needs only -fopenmp-simd (below).
find_package(Threads REQUIRED)
target_link_libraries(microplast_dem PUBLIC Threads::Threads)
if(OpenMP_CXX_FOUND)
  target_link_libraries(microplast_dem PUBLIC OpenMP::OpenMP_CXX)
endif()
microplast_set_warnings(microplast_dem)
# sqrt without the errno check (no branch + libm call per contact); results unchanged.
# -fno-trapping-math: lets the compiler compute both sides of a select (Coulomb cap,
# minimum image, periodic wrap) and blend, so those loops vectorise; no value changes
# (the code never reads the floating-point exception flags).
# -fopenmp-simd: honours `#pragma omp simd` (reductions in the vectorised loops) also in
# a build without OpenMP.
# -ffp-contract=off: no fused multiply-add contraction (GCC contracts by default even in ISO
# mode), so the kernel copies compiled for x86-64-v3/v4 (runtime dispatch, KernelIsa in
# simulation.hpp) round exactly as the generic SSE2 code: the same results on every CPU.
target_compile_options(microplast_dem PRIVATE -fno-math-errno -fno-trapping-math -fopenmp-simd -ffp-contract=off)
# Optional machine-specific build of the whole DEM library. Not needed for speed any more:
# the default build carries AVX2 and AVX-512 copies of the hot kernels and selects one at
# run time (docs/dem_speed.md). Off by default: such binaries do not run on older CPUs.
option(MICROPLAST_DEM_NATIVE "Build microplast_dem with -march=native" OFF)
if(MICROPLAST_DEM_NATIVE)
  target_compile_options(microplast_dem PRIVATE -march=native)
endif()

add_executable(microplast-dem apps/main.cpp)
target_link_libraries(microplast-dem PRIVATE microplast_dem)
target_include_directories(microplast-dem PRIVATE ${CLI11_INCLUDE_DIR})
microplast_set_warnings(microplast-dem)

add_executable(microplast-dem-bench apps/bench.cpp)
target_link_libraries(microplast-dem-bench PRIVATE microplast_dem)
target_include_directories(microplast-dem-bench PRIVATE ${CLI11_INCLUDE_DIR})
microplast_set_warnings(microplast-dem-bench)
