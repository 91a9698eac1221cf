# calibration/: 2D DEM, microstructure analysis and the fits that write the
# calibration file. Needs Eigen and GSL, never deal.II.
#
#   dem/       microplast_dem      : contact kernels, neighbour search, walls/servo,
#                                    scenarios, snapshots, checkpoints; program microplast-dem
#   analysis/  microplast_analysis : N(alpha), fabric, steady/appearing/disappearing
#                                    contacts, mobilized plane; fits (eqs. 2, 3, 7, 8, ...)
#                                    and the calibration file; program microplast-calibrate
find_package(GSL 2.6 REQUIRED)
find_package(OpenMP)
foreach(sub dem analysis)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
