# material/: the product FE users plug in. The core library needs Eigen only.
#
#   support/  microplast_support : atomic files, CSV tables, PNG figures via gnuplot
#   (core)    microplast_material: invariants, elasticity, yield functions, flow rules,
#                                  hardening, integrators, models (Eigen only)
#   io/       microplast_io      : JSON parameter / calibration files -> models
#   umat/     microplast_umat    : extern "C" umat_ (shared library, Abaqus ABI)
#   driver/   microplast-point   : material-point driver (MTest-like)
#   bench/    microplast-material-bench : Google Benchmark of the integrators
#   accuracy/ microplast-accuracy: work-precision diagrams, iso-error and failure maps
add_subdirectory(support)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/core/CMakeLists.txt)
  add_subdirectory(core)
endif()
foreach(sub io umat driver bench accuracy)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
