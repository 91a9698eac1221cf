# UMAT tests: the Fortran-ABI call (gfortran), conventions, finite-difference
# tangent, failure policy, fuzzing, helpers, docs tables.
if(NOT TARGET microplast_umat)
  message(STATUS "tests/umat: microplast_umat not built yet, skipped")
  return()
endif()
include(CheckLanguage)
check_language(Fortran)
if(CMAKE_Fortran_COMPILER)
  enable_language(Fortran)
  microplast_add_gtest(test_umat_fortran
    SOURCES test_umat_fortran.cpp call_umat.f90
    LIBS microplast_umat microplast_io microplast_material
    LABELS umat)
  target_compile_definitions(test_umat_fortran PRIVATE
    MICROPLAST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../..")
else()
  message(WARNING "tests/umat: no Fortran compiler, the Fortran-ABI UMAT test is not built")
endif()

microplast_add_gtest(test_umat
  SOURCES test_umat.cpp
  LIBS microplast_umat microplast_io microplast_material
  LABELS umat)
target_compile_definitions(test_umat PRIVATE MICROPLAST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../..")

microplast_add_gtest(test_umat_fuzz
  SOURCES test_umat_fuzz.cpp
  LIBS microplast_umat microplast_io microplast_material
  LABELS umat)

# Counts operator new: meaningless under AddressSanitizer's allocator.
microplast_add_gtest(test_umat_allocation
  SOURCES test_umat_allocation.cpp
  LIBS microplast_umat microplast_material
  LABELS umat nosanitize)
