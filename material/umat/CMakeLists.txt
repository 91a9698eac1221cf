# microplast_umat: shared library with the Abaqus-compatible entry point
# extern "C" umat_ (Fortran ABI) and C helpers for hosts (microplast/umat.h).
# The model library, io and support are linked in statically; only the C
# symbols of umat.h are exported.
if(NOT TARGET microplast_io)
  message(STATUS "material/umat: microplast_io not available yet, microplast_umat skipped")
  return()
endif()
add_library(microplast_umat SHARED src/umat.cpp)
add_library(microplast::umat ALIAS microplast_umat)
target_include_directories(microplast_umat PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(microplast_umat PRIVATE microplast_io microplast_material microplast_support)
set_target_properties(microplast_umat PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
# Keep the static libraries' C++ symbols out of the dynamic symbol table.
target_link_options(microplast_umat PRIVATE "LINKER:--exclude-libs,ALL")
microplast_set_warnings(microplast_umat)
install(TARGETS microplast_umat EXPORT microplastTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES include/microplast/umat.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/microplast)

# Adapter overhead benchmark (Google Benchmark): umat_ against Model::integrate.
if(MICROPLAST_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(microplast-umat-bench bench/umat_bench.cpp)
    target_link_libraries(microplast-umat-bench PRIVATE microplast_umat microplast_material
                          benchmark::benchmark)
    microplast_set_warnings(microplast-umat-bench)
  endif()
endif()
