# tests/fe_demo: the FE host microplast-fe-biaxial, run as a program.
if(NOT TARGET microplast-fe-biaxial)
  return()
endif()

# A linear-elastic UMAT with the Abaqus signature (analytic answers, PNEWDT).
add_library(microplast_fe_elastic_umat MODULE elastic_umat.cc)
microplast_set_warnings(microplast_fe_elastic_umat)
set_target_properties(microplast_fe_elastic_umat PROPERTIES PREFIX "lib")

find_program(MICROPLAST_MPIEXEC NAMES mpirun mpiexec)
microplast_add_gtest(fe_demo_tests SOURCES test_fe_biaxial.cc LIBS microplast_support LABELS fe_demo)
add_dependencies(fe_demo_tests microplast-fe-biaxial microplast-fe-umat-replay microplast_fe_elastic_umat)
set(_umat "")
if(TARGET microplast_umat)
  set(_umat "$<TARGET_FILE:microplast_umat>")
  add_dependencies(fe_demo_tests microplast_umat)
endif()
set(_point "")
if(TARGET microplast-point)
  set(_point "$<TARGET_FILE:microplast-point>")
  add_dependencies(fe_demo_tests microplast-point)
endif()
target_compile_definitions(fe_demo_tests PRIVATE
  FE_PROGRAM="$<TARGET_FILE:microplast-fe-biaxial>"
  FE_REPLAY_PROGRAM="$<TARGET_FILE:microplast-fe-umat-replay>"
  FE_ELASTIC_UMAT="$<TARGET_FILE:microplast_fe_elastic_umat>"
  FE_PROJECT_UMAT="${_umat}"
  FE_POINT_DRIVER="${_point}"
  FE_MPIEXEC="${MICROPLAST_MPIEXEC}"
  FE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
